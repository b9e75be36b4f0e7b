// `predyn cloth` end to end: a failing step keeps the frames computed so far.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "problems/cli/cloth_command.hpp"
#include "support/garment_files.hpp"

using namespace predyn;
using namespace predyn::test_cloth;

TEST(ClothCommand, AFailingStepKeepsTheFramesComputedSoFar) {
  // one Newton iteration cannot converge a real step: the run stops at the first motion step with
  // the time, the residual and the worst node, exit status 1, and the settled frame is written
  std::string text = sleeve_text();
  text.replace(text.find("max_newton_iterations: 500"), 26, "max_newton_iterations: 2");
  text.replace(text.find("max_step_length: 0.005"), 22, "step_halvings: 0");
  text.replace(text.find("around: 24, rings: 25"), 21, "around: 8, rings: 6");
  const auto dir = std::filesystem::temp_directory_path() / "predyn_cloth_fail";
  std::filesystem::remove_all(dir);
  std::ostringstream out, err;
  const int status = run_cloth({write_temp("fail", text), dir.string(), true, 0}, out, err);
  EXPECT_EQ(status, 1);
  EXPECT_NE(err.str().find("did not converge at t = "), std::string::npos) << err.str();
  EXPECT_NE(err.str().find(" at node "), std::string::npos) << err.str();
  EXPECT_TRUE(std::filesystem::exists(dir / "steps.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "frames" / "garment_0000.vtu"));
  EXPECT_TRUE(std::filesystem::exists(dir / "garment.pvd"));
  std::ifstream summary(dir / "summary.json");
  std::stringstream s;
  s << summary.rdbuf();
  EXPECT_NE(s.str().find("\"status\": \"failed\""), std::string::npos) << s.str();
}
