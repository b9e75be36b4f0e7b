// `predyn hand torques` and `predyn hand forces` end to end: a round trip through the files, and
// bad input that exits 2 writing nothing.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "problems/cli/hand_command.hpp"
#include "support/shipped_hand.hpp"

using namespace predyn;
using namespace predyn::test_hand;

TEST(HandCommand, TorquesThenForcesRoundTripAndBadInputExitsTwoWritingNothing) {
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("predyn_hand_test_{}", ::getpid());
  std::filesystem::remove_all(dir);
  HandCommandOptions o;
  o.posture_file = kGraspPosture;
  o.loads_file = kSource + "/problems/hand/paper_finger_forces.yaml";
  o.out_dir = (dir / "tq").string();
  o.quiet = true;
  std::ostringstream out, err;
  ASSERT_EQ(run_hand_torques(o, out, err), 0) << err.str();
  HandCommandOptions f = o;
  f.torques_file = (dir / "tq" / "torques.csv").string();
  f.out_dir = (dir / "fc").string();
  EXPECT_EQ(run_hand_forces(f, out, err), 0) << err.str();
  EXPECT_TRUE(std::filesystem::exists(dir / "fc" / "forces.csv"));
  // bad input: exit status 2, one error line, no output directory
  HandCommandOptions bad = o;
  bad.loads_file = kSource + "/problems/hand/does_not_exist.yaml";
  bad.out_dir = (dir / "bad").string();
  std::ostringstream err2;
  EXPECT_EQ(run_hand_torques(bad, out, err2), 2);
  EXPECT_NE(err2.str().find("predyn: error: "), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
  std::filesystem::remove_all(dir);
}
