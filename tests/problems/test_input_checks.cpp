// The input checks of the problem layer's readers: problem, stage, garment, motion and
// passive-torque files are read only from regular files (a device or a FIFO is an error at once),
// reject finite but absurd numbers (a bound of 1e19 is the solver's infinity, a sample spacing of
// 1e-300 s or a q of 1e308 gives NaN torques), negative weights and forces, and a second YAML
// document, and name the file, line and column of every error, the checks across fields included
// (docs/problem-format.md, walking-format.md, hand.md and cloth.md, "Ranges").
#include <gtest/gtest.h>

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "dynamics/hand/hand_io.hpp"
#include "dynamics/input_error.hpp"
#include "problems/cloth/cloth_file.hpp"
#include "problems/common/motion_csv.hpp"
#include "problems/common/passive_torque_file.hpp"
#include "problems/common/problem_file.hpp"
#include "problems/tasks.hpp"
#include "problems/walking/walking_file.hpp"
#include "support/isolated_call.hpp"
#include "support/motion_files.hpp"

using namespace predyn;
using namespace predyn::test_isolated;
using predyn::test_motion::contains;
using predyn::test_motion::TempDir;
using predyn::test_motion::write_text;

namespace {

const std::string kSource = PREDYN_SOURCE_DIR;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The 1-based line and column of offset `at` in `text`.
std::pair<int, int> line_and_column(const std::string& text, std::size_t at) {
  const std::size_t line_start = at == 0 ? std::string::npos : text.rfind('\n', at - 1);
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  const int column = static_cast<int>(at - (line_start == std::string::npos ? 0 : line_start + 1)) + 1;
  return {line, column};
}

/// `load(text)` must throw an InputError naming `file` at offset `at` of `text`, with `fragment` in
/// its message.
void expect_rejected_at_offset(const std::function<void(const std::string&)>& load, const std::string& text,
                               const std::string& file, std::size_t at, const std::string& fragment) {
  const auto [line, column] = line_and_column(text, at);
  try {
    load(text);
    ADD_FAILURE() << "accepted:\n"
                  << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.column(), column) << e.what();
    EXPECT_TRUE(contains(e.what(), fragment)) << e.what() << "\nexpected: " << fragment;
  }
}

/// The same at the one `token` of `text`.
void expect_rejected_at(const std::function<void(const std::string&)>& load, const std::string& text,
                        const std::string& file, const std::string& token, const std::string& fragment) {
  const std::size_t at = text.find(token);
  ASSERT_NE(at, std::string::npos) << token;
  ASSERT_EQ(text.find(token, at + 1), std::string::npos) << "'" << token << "' is not unique in\n"
                                                         << text;
  expect_rejected_at_offset(load, text, file, at, fragment);
}

/// `text` with its one `from` replaced by `to`.
std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "'" << from << "' is not unique";
  if (at == std::string::npos) return text;
  return text.substr(0, at) + to + text.substr(at + from.size());
}

/// An edit of a valid text (its one `from` becomes `to`) and where the error must point: at `token`,
/// a part of `to`.
struct Case {
  const char *from, *to, *token, *fragment;
};

/// Every case's text must be rejected at its token.
void expect_cases_rejected(const std::function<void(const std::string&)>& load, const std::string& text,
                           const std::string& file, const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    const std::size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    ASSERT_EQ(text.find(c.from, at + 1), std::string::npos) << "'" << c.from << "' is not unique";
    const std::size_t in_to = std::string(c.to).find(c.token);
    ASSERT_NE(in_to, std::string::npos) << c.token << " is not in " << c.to;
    expect_rejected_at_offset(load, replaced(text, c.from, c.to), file, at + in_to, c.fragment);
  }
}

// ---------------------------------------------------------------------------------------------

constexpr const char* kProblem = R"(phases:
  - name: move
    duration: 2.0
    dimension: 1
    parametrization: {type: bspline, control_points: 8, nodes: 21}
terms:
  - {name: start, type: boundary, phase: move, where: start, parameters: {channel: q, value: 0}}
  - {name: end, type: boundary, phase: move, where: end, parameters: {channel: q, value: 1}}
  - {name: effort, type: integral_squares, phase: move, weight: 1.0, parameters: {channel: qdd, weights: [1.5]}}
solver: {tolerance: 1.0e-8, max_wall_time: 60}
)";

void load_problem_text(const std::string& text) { load_problem_from_string(text, "p.yaml"); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Problem files

TEST(ProblemRanges, ABoundOfTheSolversInfinityIsRejectedAndOnlyInfMeansUnbounded) {
  ASSERT_NO_THROW(load_problem_text(kProblem));
  // Ipopt takes any bound of magnitude >= 1e19 for no bound: `value: 1e19` would be `q(T) >= 1e19`,
  // and the solve reported Success at q(T) = 0
  expect_cases_rejected(load_problem_text, kProblem, "p.yaml",
                        {{"value: 1}", "value: 1e19}", "1e19", "expected a number of magnitude below 1e+19"},
                         {"value: 1}", "value: -3e300}", "-3e300", "expected a number of magnitude below 1e+19"},
                         {"value: 1}", "lower: 1e19}", "1e19", "a finite bound of magnitude 1e+19 or more"},
                         {"value: 1}", "lower: 0, upper: -1e20}", "-1e20", "write .inf or -.inf for no bound"},
                         {"dimension: 1\n", "dimension: 1\n    bounds: {q: {lower: -1e19}}\n", "-1e19",
                          "bounds.q.lower: a finite bound of magnitude 1e+19"},
                         {"dimension: 1\n", "dimension: 1\n    initial_guess: {q: 1e300}\n", "1e300",
                          "initial_guess.q"}});
  EXPECT_NO_THROW(load_problem_text(replaced(kProblem, "value: 1}", "lower: 1, upper: .inf}")));
  EXPECT_NO_THROW(load_problem_text(replaced(kProblem, "value: 1}", "lower: 1, upper: 9.9e18}")));
}

TEST(ProblemRanges, WeightsDurationsAndSolverSettingsAreChecked) {
  expect_cases_rejected(
      load_problem_text, kProblem, "p.yaml",
      {{"weight: 1.0", "weight: -1.0", "-1.0", "weight: expected a cost weight >= 0, got -1"},
       {"weights: [1.5]", "weights: [-1.5]", "-1.5", "weights: expected weights >= 0, got -1.5"},
       {"duration: 2.0", "duration: 1e-300", "1e-300", "duration: expected seconds in [1e-06, 1e+06]"},
       {"duration: 2.0", "duration: 1e10", "1e10", "duration: expected seconds in [1e-06, 1e+06]"},
       {"duration: 2.0", "duration: 1e300", "1e300", "duration: expected a number of magnitude below 1e+19"},
       {"duration: 2.0", "duration: {free: true, lower: 1e-9, upper: 3}", "1e-9", "duration.lower: expected seconds"},
       {"tolerance: 1.0e-8", "tolerance: 1e3", "1e3", "solver tolerance must be <= 1"},
       {"max_wall_time: 60", "max_wall_time: 1e9", "1e9", "solver max_wall_time must be <= 1e+07 s"}});
  // the ODE's parameters are read (they were dropped when the `dynamics` mapping was read)
  const std::string brachistochrone = read_file(kSource + "/problems/examples/brachistochrone.yaml");
  expect_cases_rejected(load_problem_text, brachistochrone, "p.yaml",
                        {{"gravity: 9.81", "gravity: 1e6", "1e6", "brachistochrone gravity must be <= 100 m/s^2"},
                         {"gravity: 9.81", "gravity: -9.81", "-9.81", "brachistochrone gravity must be > 0"}});
}

TEST(ProblemRanges, APhaseOfTooManyValuesIsRejectedBeforeAnythingIsAllocated) {
  // every integer in its range, but 1000 x 1e6 control points would be 8 GB (run in a child with a
  // memory cap, for the code that would try)
  const std::string text = replaced(replaced(kProblem, "dimension: 1\n", "dimension: 1000\n"), "control_points: 8",
                                    "control_points: 1000000");
  const auto [line, column] = line_and_column(text, text.find("1000000"));
  const Outcome o = isolated([&] { load_problem_text(text); });
  ASSERT_EQ(o.kind, Outcome::input_error) << describe(o);
  EXPECT_EQ(o.message.rfind(fmt::format("p.yaml:{}:{}: ", line, column), 0), 0u) << o.message;
  EXPECT_TRUE(contains(o.message, "dimension 1000 x control_points 1000000 = 1000000000 values, more than the 10000000"))
      << o.message;
  const std::string collocation =
      "phases:\n  - name: slide\n    duration: 1.0\n    dimension: 2000\n"
      "    parametrization: {type: collocation, scheme: hermite_simpson, intervals: 5000000, dynamics: double_integrator}\n";
  const Outcome c = isolated([&] { load_problem_text(collocation); });
  ASSERT_EQ(c.kind, Outcome::input_error) << describe(c);
  EXPECT_TRUE(contains(c.message, "(states 4000 + controls 2000) x 10000001 nodes")) << c.message;
}

TEST(ProblemRanges, ASecondYamlDocumentIsRejectedAtItsStart) {
  expect_rejected_at(load_problem_text, std::string(kProblem) + "---\nsolver: {tolerance: 1.0e-3}\n", "p.yaml", "---",
                     "a second YAML document");
}

TEST(ProblemRanges, AGraspRejectsNegativeForcesAndAbsurdObjects) {
  const std::string file = kSource + "/problems/hand/grasp_cylinder.yaml";
  const std::string text = read_file(file);
  // resolved against the shipped file's folder, so that its relative paths hold
  const std::string name = kSource + "/problems/hand/grasp_cylinder_variant.yaml";
  const auto load = [&](const std::string& t) { load_problem_from_string(t, name, task_terms()); };
  ASSERT_NO_THROW(load(text));
  expect_cases_rejected(
      load, text, name,
      {{"min_normal_force: 0.3", "min_normal_force: -1", "-1", "min_normal_force: expected a number in [0, 10000] N"},
       {"friction: 0.6", "friction: 1e6", "1e6", "friction: expected mu <= 10"},
       {"radius: 0.02", "radius: 1e5", "1e5", "object radius: expected at most 1 m"},
       {"mass: 0.5", "mass: 1e9", "1e9", "object mass: expected at most 100 kg"},
       {"position: [0.09, 0.005, -0.045]", "position: [0.09, 0.005, -4.5e3]", "-4.5e3",
        "object position: expected numbers in [-10, 10] m"}});
}

// ---------------------------------------------------------------------------------------------
// Motion files

class MotionRanges : public test_motion::TinyModelTest {};

TEST_F(MotionRanges, TimeStepsAndJointValuesBeyondTheirRangesAreRejectedWithRowAndColumn) {
  // samples 1e-300 s apart: every torque came out NaN
  expect_read_rejected(write_motion("time,lift,shoulder,elbow\n0,0,0.1,0.2\n1e-300,0,0.2,0.3\n1,0,0.3,0.4\n"), 3, 1,
                       "time step 1e-300 s after line 2 is below 1e-06 s");
  // q = 1e308 in one sample: the spline's derivatives overflow
  expect_read_rejected(write_motion("time,lift,shoulder,elbow\n0,0,0.1,0.2\n0.1,0,1e308,0.3\n0.2,0,0.3,0.4\n"), 3, 3,
                       "expected a number in [-1e+06, 1e+06] (rad, m and their rates) in column 'shoulder'");
  expect_read_rejected(
      write_motion("time,lift,shoulder,elbow,qd_lift,qd_shoulder,qd_elbow\n0,0,0,0,0,0,0\n0.1,0,0,0,0,0,-2e6\n"), 3, 7,
      "in column 'qd_elbow'");
  expect_read_rejected(write_motion("time,lift,shoulder,elbow,qdd_lift,qdd_shoulder,qdd_elbow\n0,0,0,0,0,1e300,0\n"
                                    "0.1,0,0,0,0,0,0\n"),
                       2, 6, "in column 'qdd_shoulder'");
  expect_read_rejected(write_motion("time,lift,shoulder,elbow\n0,0,0,0\n1e300,0,0,0\n"), 3, 1,
                       "expected a number in [-1e+06, 1e+06] s in column 'time'");
  // the shipped motions are in range
  const Model lower_body = load_model(test_motion::lower_body_path());
  EXPECT_NO_THROW(read_motion_csv(test_motion::sample_motion_path(), lower_body));
  EXPECT_NO_THROW(read_motion_csv(kSource + "/problems/data/obstacle_walk_18dof.csv", lower_body));
  EXPECT_NO_THROW(read_motion_csv(kSource + "/problems/data/muscles_motion_55dof.csv",
                                  load_model(kSource + "/dynamics/models/whole_body_55dof.yaml")));
}

// ---------------------------------------------------------------------------------------------
// Devices and FIFOs: every reader of the layer

TEST(InputFiles, DevicesAndFifosAreRejectedAtOnceByEveryReader) {
  TempDir dir;
  const std::string fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const Model tiny = load_model_from_string(test_motion::kTinyModel, "tiny.yaml");
  const std::string no_regular = "not a regular file (a device, FIFO or folder)";
  for (const std::string& p : {std::string("/dev/zero"), std::string("/dev/urandom"), fifo}) {
    SCOPED_TRACE(p);
    expect_quick_input_error([&] { load_problem_file(p); }, p, "problem file: " + no_regular);
    expect_quick_input_error([&] { read_motion_csv(p, tiny); }, p, "motion file: " + no_regular);
    expect_quick_input_error([&] { load_passive_torques(p, tiny); }, p, "passive-torque file: " + no_regular);
    expect_quick_input_error([&] { load_walking_stage_file(p); }, p, "walking stage file: " + no_regular);
    expect_quick_input_error([&] { load_cloth_scenario(p); }, p, "garment file: " + no_regular);
  }
  // a model or a solution file named by a problem file
  const std::string problem = dir / "p.yaml";
  write_text(problem, "model: " + fifo + "\n" + kProblem);
  expect_quick_input_error([&] { load_problem_file(problem); }, fifo, "model file: " + no_regular);
  write_text(problem, replaced(kProblem, "dimension: 1\n", "dimension: 1\n    initial_guess: {solution: /dev/zero}\n"));
  expect_quick_input_error([&] { load_problem_file(problem); }, "/dev/zero", "solution file: " + no_regular);
}

// ---------------------------------------------------------------------------------------------
// Passive-torque files

TEST(PassiveTorqueRanges, AnglesCoefficientsAndDampingAreBounded) {
  TempDir dir;
  const Model tiny = load_model_from_string(test_motion::kTinyModel, "tiny.yaml");
  const std::string file = dir / "law.yaml";
  const auto load = [&](const std::string& text) {
    write_text(file, text);
    load_passive_torques(file, tiny);
  };
  const std::string law = R"(laws:
  - joint: shoulder
    reference_angle: 0.1
    angle_coefficients: [0.0, 2.0]
    damping: -0.05
    angle_range: [-1.0, 1.0]
)";
  ASSERT_NO_THROW(load(law));
  expect_cases_rejected(
      load, law, file,
      {{"reference_angle: 0.1", "reference_angle: 1e300", "1e300", "expected a number of magnitude below 1e+19"},
       {"reference_angle: 0.1", "reference_angle: 1e3", "1e3", "reference_angle: expected numbers in [-6.28319, 6.28319] rad"},
       {"[0.0, 2.0]", "[0.0, 2e9]", "2e9", "angle_coefficients: expected a number in [-1e+06, 1e+06] N m/rad^i"},
       {"damping: -0.05", "damping: -1e8", "-1e8", "damping: expected a number in [-10000, 10000] N m s/rad"},
       {"angle_range: [-1.0, 1.0]", "angle_range: [-1.0, \"1e5 deg\"]", "\"1e5 deg\"", "angle_range: expected numbers in"}});
  expect_rejected_at(load, law + "---\nlaws: []\n", file, "---", "a second YAML document");
  EXPECT_NO_THROW(load_passive_torques(kSource + "/problems/cloth/pants_2mm_knee_law.yaml",
                                       load_model(test_motion::lower_body_path())));
}

// ---------------------------------------------------------------------------------------------
// Walking stage files

namespace {

/// problems/walking/normal.yaml with its model path made absolute, written to `path` when loaded.
std::string normal_stage_text() {
  std::string text = read_file(kSource + "/problems/walking/normal.yaml");
  return replaced(text, "model: ../../dynamics/models/lower_body_18dof.yaml",
                  "model: " + kSource + "/dynamics/models/lower_body_18dof.yaml");
}

}  // namespace

TEST(WalkingRanges, GaitFractionsAreCheckedAgainstEachOtherAtTheFieldThatBreaksThem) {
  TempDir dir;
  const std::string file = dir / "normal.yaml";
  const auto load = [&](const std::string& text) {
    write_text(file, text);
    load_walking_stage_file(file);
  };
  const std::string text = normal_stage_text();
  ASSERT_NO_THROW(load(text));
  // the push-off and heel-rocker fractions were checked only when the stage was built, with no
  // position in the file
  expect_cases_rejected(
      load, text, file,
      {{"push_off: 0.2 ", "push_off: 0.05 ", "0.05", "gait: the push-off fraction 0.05 must lie in [double support 0.1, 0.5)"},
       {"heel_rocker: 0.05 ", "heel_rocker: 0.15 ", "0.15", "gait: the heel-rocker fraction 0.15 must lie in (0, double support 0.1]"},
       {"clearance: 0.02 ", "clearance: 5 ", "5", "clearance: expected a number in [0, 0.3] m, got 5"},
       {"clearance: 0.02 ", "clearance: -0.1 ", "-0.1", "clearance: expected a number in [0, 0.3] m"}});
  // without push_off, a double support above the default push-off is where the error points
  std::string no_push_off = text;
  no_push_off.erase(no_push_off.find("  push_off:"), no_push_off.find('\n', no_push_off.find("  push_off:")) -
                                                         no_push_off.find("  push_off:") + 1);
  expect_cases_rejected(load, no_push_off, file,
                        {{"double_support: 0.1 ", "double_support: 0.3 ", "0.3",
                          "gait: the push-off fraction 0.2 must lie in [double support 0.3, 0.5)"}});
  expect_rejected_at(load, text + "---\nstage: final\n", file, "---", "a second YAML document");
  for (const char* stage : {"initial", "normal", "final"})
    EXPECT_NO_THROW(load_walking_stage_file(kSource + "/problems/walking/" + stage + ".yaml")) << stage;
}

// ---------------------------------------------------------------------------------------------
// Garment files

TEST(GarmentRanges, AnEmptyFileNamesTheFileAndItsFirstLine) {
  TempDir dir;
  const std::string file = dir / "garment.yaml";
  for (const char* text : {"", "# a comment only\n", "just a string\n", "- a\n- list\n"}) {
    SCOPED_TRACE(text);
    write_text(file, text);
    try {
      load_cloth_scenario(file);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), file);
      EXPECT_EQ(e.line(), 1) << e.what();
      EXPECT_EQ(e.column(), 1) << e.what();
      EXPECT_TRUE(contains(e.what(), "garment file: expected a mapping")) << e.what();
    }
  }
}

TEST(GarmentRanges, LengthsForcesAnglesAndMaterialsAreBounded) {
  TempDir dir;
  const std::string file = dir / "sleeve.yaml";
  const auto load = [&](const std::string& text) {
    write_text(file, text);
    load_cloth_scenario(file);
  };
  const std::string text = read_file(kSource + "/problems/cloth/sleeve.yaml");
  ASSERT_NO_THROW(load(text));
  expect_cases_rejected(
      load, text, file,
      {{"radius: 0.06,", "radius: 6e3,", "6e3", "garment.tube.radius: expected a number in (0, 100] m"},
       {"start: [-0.30, 0, 0]", "start: [-0.30, 1e5, 0]", "1e5", "garment.tube.start: expected numbers in [-100, 100] m"},
       {"gravity: [0, -9.81, 0]", "gravity: [0, -9.81e5, 0]", "-9.81e5", "gravity: expected numbers in [-100, 100] m/s^2"},
       {"angles_deg: [0, 57]", "angles_deg: [0, 5.7e7]", "5.7e7", "angles_deg: expected a number in [-3600, 3600] deg"},
       {"stiffness: 1.0e8", "stiffness: 1.0e18", "1.0e18", "contact.stiffness: expected a number in (0, 1e+15] N/m^3"},
       {"young_warp: 1.2e6", "young_warp: 1.2e16", "1.2e16", "material.young_warp: expected a number in (0, 1e+12] Pa"},
       {"density: 436", "density: 4.36e8", "4.36e8", "material.density: expected a number in [0, 100000] kg/m^3"},
       {"duration: 1.0", "duration: 1.0e9", "1.0e9", "simulation.duration: expected a number in (0, 1e+06] s"}});
  expect_rejected_at(load, text + "---\nname: another\n", file, "---", "a second YAML document");
}

// ---------------------------------------------------------------------------------------------
// Every shipped file is in range

TEST(ShippedFiles, EveryShippedProblemStageGarmentAndHandFileLoads) {
  namespace fs = std::filesystem;
  const auto yaml_files = [](const std::string& folder) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(kSource + "/" + folder))
      if (e.path().extension() == ".yaml") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    EXPECT_FALSE(files.empty()) << folder;
    return files;
  };
  for (const std::string& f : yaml_files("problems/examples")) EXPECT_NO_THROW(load_problem_file(f, task_terms())) << f;
  for (const char* folder : {"problems/walking", "problems/walking/whole_body"})
    for (const std::string& f : yaml_files(folder)) EXPECT_NO_THROW(load_walking_stage_file(f)) << f;
  for (const std::string& f : yaml_files("problems/cloth")) {
    if (!contains(f, "_law.yaml")) {
      EXPECT_NO_THROW(load_cloth_scenario(f)) << f;
    }
  }
  const auto hand = hand::load_hand(kSource + "/dynamics/models/hand_25dof_contacts.yaml");
  hand::HandStatics statics(*hand);
  for (const std::string& f : yaml_files("problems/hand")) {
    if (contains(f, "loads") || contains(f, "forces")) EXPECT_NO_THROW(hand::read_loads(f, statics)) << f;
    else if (contains(f, "posture")) EXPECT_NO_THROW(hand::read_posture(f, *hand)) << f;
    else EXPECT_NO_THROW(load_problem_file(f, task_terms())) << f;
  }
}
