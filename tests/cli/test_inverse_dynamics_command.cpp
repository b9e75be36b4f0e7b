// `predyn inverse-dynamics` end to end: bad motion files rejected by the reader and by the command
// alike, the sample motion's torques, ZMP and centre of mass, flight samples, and outputs that are
// written atomically or not at all. Suite names start with "motion" so that `ctest -R motion`
// selects them with the motion file tests.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "dynamics/lagrangian.hpp"
#include "dynamics/model_io.hpp"
#include "dynamics/whole_body.hpp"
#include "problems/cli/inverse_dynamics_command.hpp"
#include "problems/common/motion_csv.hpp"
#include "support/motion_files.hpp"

using namespace predyn;
using namespace predyn::test_motion;
namespace fs = std::filesystem;

// =============================================================================================
// Bad motion files

class motion_csv : public TinyModelTest {
 protected:
  /// The file must be rejected at (line, column) with `fragment` in the message, by the reader and by
  /// the command (exit status 2, one error line, no output file).
  void expect_rejected(const std::string& text, int line, int column, const std::string& fragment) {
    const std::string path = write_motion(text);
    expect_rejected_path(path, line, column, fragment);
  }
  void expect_rejected_path(const std::string& path, int line, int column, const std::string& fragment) {
    const std::string where = expect_read_rejected(path, line, column, fragment);
    const std::string out = dir_ / "tau.csv";
    std::ostringstream err;
    EXPECT_EQ(run_inverse_dynamics(model_path_, path, out, err), 2);
    EXPECT_FALSE(fs::exists(out));
    const std::string msg = err.str();
    EXPECT_EQ(msg.rfind("predyn: error: ", 0), 0u) << msg;
    EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;
    EXPECT_TRUE(contains(msg, where)) << msg;
    EXPECT_TRUE(contains(msg, fragment)) << msg;
  }
};

TEST_F(motion_csv, RejectsUnreadableFiles) {
  expect_rejected_path(dir_ / "no_such_motion.csv", 0, 0, "No such file or directory");
  fs::create_directory(dir_ / "a_directory.csv");
  expect_rejected_path(dir_ / "a_directory.csv", 0, 0, "Is a directory");
}

TEST_F(motion_csv, RejectsEmptyFiles) {
  expect_rejected("", 1, 1, "empty file: expected a header line");
  expect_rejected("\n  \r\n\n", 1, 1, "empty file");
}

TEST_F(motion_csv, RejectsBadHeaders) {
  const std::string rows = kTinyRows;
  expect_rejected("time,lift,shoulder,elbw\n" + rows, 1, 4, "unknown column 'elbw'");
  expect_rejected("time,lift,shoulder,elbw\n" + rows, 1, 4, "did you mean 'elbow'?");
  expect_rejected("time,lift,shoulder,elbw\n" + rows, 1, 4, "(lift, shoulder, elbow)");
  expect_rejected("time,lift,shoulder,elbow,qd_wrist\n" + rows, 1, 5, "unknown column 'qd_wrist'");
  expect_rejected("time,lift,shoulder,elbow,lift\n" + rows, 1, 5, "duplicate column 'lift' (first in column 2)");
  expect_rejected("time,lift,time,shoulder,elbow\n" + rows, 1, 3, "duplicate column 'time' (first in column 1)");
  expect_rejected("time,lift,,elbow\n" + rows, 1, 3, "empty column name");
  expect_rejected("time,lift\n0,0\n1,1\n", 1, 0, "missing position column(s) shoulder, elbow");
  expect_rejected("lift,shoulder,elbow\n0,0,0\n1,1,1\n", 1, 0, "no 'time' column");
  expect_rejected("time,lift,shoulder,elbow,qd_lift,qd_elbow\n0,0,0,0,0,0\n1,1,1,1,1,1\n", 1, 0,
                  "missing column(s) qd_shoulder: give qd_<joint> for every joint or for none");
  expect_rejected("time,lift,shoulder,elbow,qdd_shoulder\n0,0,0,0,0\n1,1,1,1,1\n", 1, 0,
                  "missing column(s) qdd_lift, qdd_elbow");
  expect_rejected(rows, 1, 1, "missing header line: expected 'time,<joint names>...' on line 1, found the number '0'");
  expect_rejected("\ntime,lift,shoulder,elbow\n" + rows, 1, 1, "found a blank line");
  expect_rejected("time;lift;shoulder;elbow\n0;0;0;0\n", 1, 1, "expected comma-separated column names");
}

TEST_F(motion_csv, RejectsRowsWithTheWrongNumberOfFields) {
  const std::string h = kTinyHeader;
  expect_rejected(h + "0,0,0.1,0.2\n0.1,0.01,0.2\n", 3, 4, "expected 4 comma-separated fields as in the header, found 3");
  expect_rejected(h + "0,0,0.1,0.2\n0.1,0.01,0.2,0.3,7\n", 3, 5, "found 5");
  expect_rejected(h + "0,0,0.1,0.2,\n0.1,0.01,0.2,0.3\n", 2, 5, "found 5");
}

TEST_F(motion_csv, RejectsFieldsThatAreNotFiniteNumbers) {
  const std::string h = std::string(kTinyHeader) + "0,0,0.1,0.2\n";
  expect_rejected(h + "0.1,0.01,nan,0.3\n", 3, 3, "expected a finite number in column 'shoulder', found 'nan'");
  expect_rejected(h + "0.1,0.01,0.2,-inf\n", 3, 4, "expected a finite number in column 'elbow', found '-inf'");
  expect_rejected(h + "0.1,0.01,0.2,inf\n", 3, 4, "found 'inf'");
  expect_rejected(h + "0.1,1e999,0.2,0.3\n", 3, 2, "expected a finite number in column 'lift', found '1e999'");
  expect_rejected(h + "0.1,0.01,abc,0.3\n", 3, 3, "expected a number in column 'shoulder', found 'abc'");
  expect_rejected(h + "0.1,0.01,0.2.5,0.3\n", 3, 3, "found '0.2.5'");
  expect_rejected(h + "0.1,0.01,1 2,0.3\n", 3, 3, "found '1 2'");
  expect_rejected(h + "0.1,+-1,0.2,0.3\n", 3, 2, "found '+-1'");
  expect_rejected(h + "0.1,0x10,0.2,0.3\n", 3, 2, "found '0x10'");
  expect_rejected(h + "0.1,,0.2,0.3\n", 3, 2, "expected a number in column 'lift', found an empty field");
  expect_rejected(h + "x,0,0.2,0.3\n", 3, 1, "expected a number in column 'time', found 'x'");
}

TEST_F(motion_csv, RejectsTimeThatIsNotStrictlyIncreasing) {
  const std::string h = std::string(kTinyHeader) + "0,0,0.1,0.2\n0.1,0.01,0.2,0.3\n";
  expect_rejected(h + "0.1,0.02,0.25,0.35\n", 4, 1, "time must be strictly increasing: 0.1 follows 0.1 on line 3");
  expect_rejected(h + "0.05,0.02,0.25,0.35\n", 4, 1, "0.05 follows 0.1 on line 3");
  // The time column need not be first: the location names where it is.
  expect_rejected("lift,time,shoulder,elbow\n0,1,0,0\n0,0.5,0,0\n", 3, 2, "time must be strictly increasing");
}

TEST_F(motion_csv, RejectsFewerThanTwoSamples) {
  expect_rejected(kTinyHeader, 2, 1, "expected at least 2 samples after the header, found 0 (the cubic spline");
  expect_rejected(std::string(kTinyHeader) + "0,0,0.1,0.2\n\n\n", 3, 1, "found 1 (the cubic spline through q(t) needs at least 2)");
}

TEST_F(motion_csv, RejectsBlankLinesBetweenSamples) {
  expect_rejected(std::string(kTinyHeader) + "0,0,0.1,0.2\n\n0.1,0.01,0.2,0.3\n", 3, 1, "blank line between samples");
}
// =============================================================================================
// The inverse-dynamics command

TEST(motion_inverse_dynamics, SampleMotionEndToEnd) {
  TempDir dir;
  const std::string out = dir / "tau.csv";
  std::ostringstream err;
  ASSERT_EQ(run_inverse_dynamics(lower_body_path(), sample_motion_path(), out, err), 0) << err.str();
  EXPECT_EQ(err.str(), "");  // the walking motion never leaves the ground: no ZMP warning
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"tau.csv"});

  const Model model = load_model(lower_body_path());
  const Motion motion = read_motion_csv(sample_motion_path(), model);
  const Table t = parse_table(read_text(out));
  std::vector<std::string> header{"time"};
  for (const Joint& j : model.joints) header.push_back("tau_" + j.name);
  for (const char* c : {"zmp_x", "zmp_y", "com_x", "com_y", "com_z"}) header.emplace_back(c);
  ASSERT_EQ(t.header, header);
  ASSERT_EQ(t.rows.size(), motion.time.size());

  // Every row is what the library computes for that sample (17 digits printed: exact round trip).
  Data d(model);
  const int nq = model.nq;
  double mean_fz = 0.0;
  for (std::size_t s = 0; s < t.rows.size(); ++s) {
    const auto& r = t.rows[s];
    ASSERT_EQ(r.size(), header.size());
    for (double v : r) ASSERT_TRUE(std::isfinite(v)) << "row " << s;
    EXPECT_EQ(r[0], motion.time[s]);
    const VecX q = motion.q.row(s).transpose(), qd = motion.qd.row(s).transpose(), qdd = motion.qdd.row(s).transpose();
    const VecX tau = inverse_dynamics(model, d, q, qd, qdd);
    for (int j = 0; j < nq; ++j) EXPECT_EQ(r[1 + j], tau[j]) << "row " << s << " joint " << j;
    const Eigen::Vector2d z = zmp(model, d);
    EXPECT_EQ(r[t.column("zmp_x")], z.x());
    EXPECT_EQ(r[t.column("zmp_y")], z.y());
    const Vec3 c = center_of_mass(model, d, q);
    EXPECT_NEAR(r[t.column("com_x")], c.x(), 1e-12);
    EXPECT_NEAR(r[t.column("com_y")], c.y(), 1e-12);
    EXPECT_NEAR(r[t.column("com_z")], c.z(), 1e-12);
    // The world-z slider at the root carries the whole vertical ground force m (c̈_z + g).
    mean_fz += r[t.column("tau_pelvis_tz")] / static_cast<double>(t.rows.size());
  }
  const double weight = model.total_mass * 9.81;
  EXPECT_NEAR(mean_fz, weight, 0.1 * weight);
}

TEST(motion_inverse_dynamics, StaticPostureZmpIsTheCentreOfMassGroundProjection) {
  TempDir dir;
  const Model model = load_model(lower_body_path());
  // A non-trivial posture: pelvis moved, turned and tilted, one knee bent, hips and ankles off zero.
  std::vector<double> q(model.nq, 0.0);
  const std::vector<std::pair<const char*, double>> pose{
      {"pelvis_tx", 0.4}, {"pelvis_ty", -0.1}, {"pelvis_tz", -0.05}, {"pelvis_rz", 0.3}, {"pelvis_rx", 0.05}, {"pelvis_ry", 0.1}, {"right_hip_flexion", 0.35}, {"right_knee_flexion", 0.8}, {"left_hip_adduction", -0.1}, {"left_ankle_dorsiflexion", 0.15}, {"right_ankle_inversion", 0.1}, {"left_hip_rotation", 0.2}};
  for (const auto& [name, v] : pose) q[model.joint_index(name)] = v;
  std::string text = "time";
  for (const Joint& j : model.joints) text += "," + j.name;
  text += "\n";
  for (double t : {0.0, 0.1, 0.25, 0.3, 0.5}) {
    text += fmt::format("{}", t);
    for (double v : q) text += fmt::format(",{:.17g}", v);
    text += "\n";
  }
  const std::string motion = dir / "static.csv", out = dir / "tau.csv";
  write_text(motion, text);
  std::ostringstream err;
  ASSERT_EQ(run_inverse_dynamics(lower_body_path(), motion, out, err), 0) << err.str();
  EXPECT_EQ(err.str(), "");
  const Table t = parse_table(read_text(out));
  ASSERT_EQ(t.rows.size(), 5u);
  for (const auto& r : t.rows) {
    EXPECT_NEAR(r[t.column("zmp_x")], r[t.column("com_x")], 1e-9);
    EXPECT_NEAR(r[t.column("zmp_y")], r[t.column("com_y")], 1e-9);
    EXPECT_NEAR(r[t.column("tau_pelvis_tz")], model.total_mass * 9.81, 1e-9 * model.total_mass * 9.81);
  }
}

TEST(motion_inverse_dynamics, FlightSamplesGetNanZmpAndOneWarning) {
  TempDir dir;
  const std::string model = dir / "tiny.yaml", motion = dir / "drop.csv", out = dir / "tau.csv";
  write_text(model, kTinyModel);
  // lift(t) = 2.5 t² − 5 t³: q̈ = 5 − 30 t drops below −g for t > 0.4937 (6 of the 11 samples).
  std::string text = kTinyHeader;
  for (int i = 0; i <= 10; ++i) {
    const double t = 0.1 * i;
    text += fmt::format("{:.17g},{:.17g},0.3,-0.2\n", t, 2.5 * t * t - 5 * t * t * t);
  }
  write_text(motion, text);
  std::ostringstream err;
  ASSERT_EQ(run_inverse_dynamics(model, motion, out, err), 0) << err.str();
  EXPECT_EQ(err.str(),
            "predyn: warning: 6 of 11 samples have a vertical ground force <= 0 (flight or free fall); their zmp_x, "
            "zmp_y are nan\n");
  const Table t = parse_table(read_text(out));
  ASSERT_EQ(t.rows.size(), 11u);
  for (std::size_t s = 0; s < t.rows.size(); ++s) {
    const bool flight = s >= 5;
    EXPECT_EQ(std::isnan(t.rows[s][t.column("zmp_x")]), flight) << s;
    EXPECT_EQ(std::isnan(t.rows[s][t.column("zmp_y")]), flight) << s;
    EXPECT_TRUE(std::isfinite(t.rows[s][t.column("com_z")]));
    EXPECT_TRUE(std::isfinite(t.rows[s][t.column("tau_lift")]));
  }
}

TEST(motion_inverse_dynamics, ErrorKeepsThePreviousOutputUntouched) {
  TempDir dir;
  const std::string model = dir / "tiny.yaml", motion = dir / "bad.csv", out = dir / "tau.csv";
  write_text(model, kTinyModel);
  write_text(motion, std::string(kTinyHeader) + "0,0,0,0\n0.1,0,oops,0\n");
  write_text(out, "an earlier result\n");
  std::ostringstream err;
  EXPECT_EQ(run_inverse_dynamics(model, motion, out, err), 2);
  EXPECT_EQ(err.str(), "predyn: error: " + motion + ":3:3: expected a number in column 'shoulder', found 'oops'\n");
  EXPECT_EQ(read_text(out), "an earlier result\n");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"bad.csv", "tau.csv", "tiny.yaml"}));
}

TEST(motion_inverse_dynamics, BadModelOrUnwritableOutputIsOneErrorLine) {
  TempDir dir;
  const std::string model = dir / "tiny.yaml", motion = dir / "m.csv";
  write_text(model, kTinyModel);
  write_text(motion, std::string(kTinyHeader) + kTinyRows);
  {
    std::ostringstream err;
    EXPECT_EQ(run_inverse_dynamics(dir / "missing.yaml", motion, dir / "tau.csv", err), 2);
    const std::string msg = err.str();
    EXPECT_EQ(msg.rfind("predyn: error: " + dir / "missing.yaml", 0), 0u) << msg;
    EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1);
  }
  {
    const std::string out = dir / "no_dir/tau.csv";
    std::ostringstream err;
    EXPECT_EQ(run_inverse_dynamics(model, motion, out, err), 2);
    const std::string msg = err.str();
    EXPECT_TRUE(contains(msg, out) && contains(msg, "No such file or directory")) << msg;
    EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1);
  }
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"m.csv", "tiny.yaml"}));
}

TEST(motion_inverse_dynamics, RefusesToOverwriteAnInput) {
  TempDir dir;
  const std::string model = dir / "tiny.yaml", motion = dir / "m.csv";
  write_text(model, kTinyModel);
  const std::string text = std::string(kTinyHeader) + kTinyRows;
  write_text(motion, text);
  std::ostringstream err;
  EXPECT_EQ(run_inverse_dynamics(model, motion, dir.path().string() + "/./m.csv", err), 2);
  EXPECT_TRUE(contains(err.str(), "is the motion file")) << err.str();
  EXPECT_EQ(read_text(motion), text);
  std::ostringstream err2;
  EXPECT_EQ(run_inverse_dynamics(model, motion, model, err2), 2);
  EXPECT_TRUE(contains(err2.str(), "is the model file")) << err2.str();
  EXPECT_EQ(read_text(model), kTinyModel);
}
