// Motion files, the cubic spline, atomic output and the inverse-dynamics command end to end.
// Suite names start with "motion" so that `ctest -R motion` selects them all.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <span>
#include <sstream>

#include "dynamics/input_error.hpp"
#include "dynamics/lagrangian.hpp"
#include "dynamics/model_io.hpp"
#include "dynamics/whole_body.hpp"
#include "problems/cli/inverse_dynamics_command.hpp"
#include "problems/common/atomic_file.hpp"
#include "problems/common/motion_csv.hpp"

using namespace predyn;
namespace fs = std::filesystem;

namespace {

/// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = fs::temp_directory_path() /
            ("predyn_test_motion_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }
  /// Names of the entries in the directory (to see that no temporary file was left behind).
  std::vector<std::string> entries() const {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(path_)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }

 private:
  fs::path path_;
};

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// A 3-joint arm on a vertical slider: small enough to write motion files by hand.
constexpr const char* kTinyModel = R"(name: tiny
joints:
  - name: lift
    parent: world
    type: prismatic
    actuated: false
    limits: {position: [-10, 10]}
    segment: {mass: 2.0, com: [0, 0, 0], inertia: [0.01, 0.01, 0.01, 0, 0, 0]}
  - name: shoulder
    parent: lift
    type: revolute
    origin: {rpy: ["90 deg", 0, 0]}
    dh: {a: 0.5}
    limits: {position: [-3, 3]}
    segment: {mass: 1.0, com: [-0.25, 0, 0], inertia: [0.001, 0.02, 0.02, 0, 0, 0]}
  - name: elbow
    parent: shoulder
    type: revolute
    dh: {a: 0.4}
    limits: {position: [-3, 3]}
    segment: {mass: 0.5, com: [-0.2, 0, 0], inertia: [0.001, 0.01, 0.01, 0, 0, 0]}
)";

constexpr const char* kTinyHeader = "time,lift,shoulder,elbow\n";
constexpr const char* kTinyRows = "0,0,0.1,0.2\n0.1,0.01,0.2,0.3\n0.2,0.02,0.25,0.35\n0.3,0.03,0.3,0.4\n";

std::string lower_body_path() { return std::string(PREDYN_MODELS_DIR) + "/lower_body_18dof.yaml"; }
std::string sample_motion_path() { return std::string(PREDYN_SOURCE_DIR) + "/problems/data/sample_motion_18dof.csv"; }

/// Splits a CSV text produced by format_csv into header names and numeric rows.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Table parse_table(const std::string& text) {
  Table t;
  std::istringstream in(text);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string field;
    std::vector<double> row;
    while (std::getline(ls, field, ',')) {
      if (first) t.header.push_back(field);
      else row.push_back(std::strtod(field.c_str(), nullptr));  // strtod reads "nan" too
    }
    if (!first) t.rows.push_back(row);
    first = false;
  }
  return t;
}

}  // namespace

// =============================================================================================
// CubicSpline

TEST(motion_spline, ExactOnCubicPolynomialsWithUnevenKnots) {
  auto p = [](double t) { return 0.7 - 1.3 * t + 0.4 * t * t + 2.1 * t * t * t; };
  auto dp = [](double t) { return -1.3 + 0.8 * t + 6.3 * t * t; };
  auto ddp = [](double t) { return 0.8 + 12.6 * t; };
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> step(0.05, 0.6);
  for (int n : {4, 5, 9, 40}) {
    SCOPED_TRACE(n);
    std::vector<double> t{-0.8}, y;
    for (int i = 1; i < n; ++i) t.push_back(t.back() + step(rng));
    for (double ti : t) y.push_back(p(ti));
    const CubicSpline s(t, y);
    ASSERT_EQ(s.size(), static_cast<std::size_t>(n));
    // At the knots, between them, and (the end pieces continue the cubic) slightly outside.
    std::vector<double> at = t;
    for (int i = 0; i + 1 < n; ++i) at.push_back(0.5 * (t[i] + t[i + 1]));
    at.push_back(t.front() - 0.1);
    at.push_back(t.back() + 0.1);
    for (double x : at) {
      const auto d = s.evaluate(x);
      const double scale = 1.0 + std::pow(std::abs(x), 3);  // size of the data near x
      EXPECT_NEAR(d.value, p(x), 1e-12 * scale) << x;
      EXPECT_NEAR(d.first, dp(x), 1e-10 * scale) << x;
      EXPECT_NEAR(d.second, ddp(x), 1e-9 * scale) << x;
      EXPECT_EQ(s.value(x), d.value);
      EXPECT_EQ(s.first_derivative(x), d.first);
      EXPECT_EQ(s.second_derivative(x), d.second);
    }
  }
}

TEST(motion_spline, ThreeKnotsGiveTheParabolaTwoTheLine) {
  {
    const std::vector<double> t{0.0, 0.3, 1.0};
    std::vector<double> y;
    for (double x : t) y.push_back(2.0 - x + 3.0 * x * x);
    const CubicSpline s(t, y);
    for (double x : {0.0, 0.1, 0.3, 0.77, 1.0}) {
      EXPECT_NEAR(s.value(x), 2.0 - x + 3.0 * x * x, 1e-13);
      EXPECT_NEAR(s.first_derivative(x), -1.0 + 6.0 * x, 1e-12);
      EXPECT_NEAR(s.second_derivative(x), 6.0, 1e-11);
    }
  }
  {
    const std::vector<double> t{1.0, 3.0}, y{5.0, 1.0};
    const CubicSpline s(t, y);
    for (double x : {1.0, 2.5, 3.0}) {
      EXPECT_NEAR(s.value(x), 5.0 - 2.0 * (x - 1.0), 1e-14);
      EXPECT_NEAR(s.first_derivative(x), -2.0, 1e-14);
      EXPECT_EQ(s.second_derivative(x), 0.0);
    }
  }
}

TEST(motion_spline, InterpolatesWithContinuousSecondDerivative) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> t{0.0}, y{u(rng)};
  for (int i = 1; i < 25; ++i) {
    t.push_back(t.back() + 0.02 + 0.1 * (u(rng) + 1.0));
    y.push_back(u(rng));
  }
  const CubicSpline s(t, y);
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(s.value(t[i]), y[i], 1e-14);
    EXPECT_NEAR(s.second_derivative(t[i]), s.knot_second_derivatives()[i], 1e-9);
  }
  const double eps = 1e-9;
  for (std::size_t i = 1; i + 1 < t.size(); ++i) {  // left and right limits agree at interior knots
    const auto l = s.evaluate(t[i] - eps), r = s.evaluate(t[i] + eps);
    EXPECT_NEAR(l.value, r.value, 1e-7);
    EXPECT_NEAR(l.first, r.first, 1e-5);
    EXPECT_NEAR(l.second, r.second, 1e-3);
  }
}

TEST(motion_spline, ConvergesAtTheExpectedOrderOnSmoothData) {
  // Max errors of value, q̇ and q̈ on sin over [0, 2]: O(h⁴), O(h³), O(h²) for not-a-knot.
  auto errors = [](int n) {
    std::vector<double> t, y;
    for (int i = 0; i < n; ++i) {
      t.push_back(2.0 * i / (n - 1));
      y.push_back(std::sin(t.back()));
    }
    const CubicSpline s(t, y);
    std::array<double, 3> e{0, 0, 0};
    for (int k = 0; k <= 1000; ++k) {
      const double x = 2.0 * k / 1000;
      const auto d = s.evaluate(x);
      e[0] = std::max(e[0], std::abs(d.value - std::sin(x)));
      e[1] = std::max(e[1], std::abs(d.first - std::cos(x)));
      e[2] = std::max(e[2], std::abs(d.second + std::sin(x)));
    }
    return e;
  };
  const auto coarse = errors(11), fine = errors(21);
  EXPECT_GT(coarse[0] / fine[0], 12.0);  // ~16
  EXPECT_GT(coarse[1] / fine[1], 6.0);   // ~8
  EXPECT_GT(coarse[2] / fine[2], 3.0);   // ~4
  EXPECT_LT(fine[0], 1e-5);
}

TEST(motion_spline, ConstantDataHasExactlyZeroDerivatives) {
  const std::vector<double> t{0.0, 0.01, 0.02, 0.05, 0.06, 0.1}, y(6, 0.4372);
  const CubicSpline s(t, y);
  for (double x : t) {
    EXPECT_EQ(s.value(x), 0.4372);
    EXPECT_EQ(s.first_derivative(x), 0.0);
    EXPECT_EQ(s.second_derivative(x), 0.0);
  }
}

TEST(motion_spline, RejectsBadKnots) {
  const std::vector<double> one{0.0}, two{0.0, 1.0}, three{0.0, 1.0, 2.0}, flat{0.0, 1.0, 1.0},
      nan{0.0, std::nan(""), 2.0};
  EXPECT_THROW(CubicSpline(one, one), std::invalid_argument);
  EXPECT_THROW(CubicSpline(two, three), std::invalid_argument);
  EXPECT_THROW(CubicSpline(flat, three), std::invalid_argument);
  EXPECT_THROW(CubicSpline(three, nan), std::invalid_argument);
  EXPECT_THROW(CubicSpline().value(0.0), std::logic_error);
}

// =============================================================================================
// Reading motions

class motion_csv : public ::testing::Test {
 protected:
  void SetUp() override {
    model_path_ = dir_ / "tiny.yaml";
    write_text(model_path_, kTinyModel);
    model_ = load_model(model_path_);
  }
  std::string write_motion(const std::string& text) {
    const std::string p = dir_ / "motion.csv";
    write_text(p, text);
    return p;
  }

  /// The file must be rejected at (line, column) with `fragment` in the message, by the reader and by
  /// the command (exit status 2, one error line, no output file).
  void expect_rejected(const std::string& text, int line, int column, const std::string& fragment) {
    const std::string path = write_motion(text);
    expect_rejected_path(path, line, column, fragment);
  }
  void expect_rejected_path(const std::string& path, int line, int column, const std::string& fragment) {
    std::string where = path;
    if (line > 0) where += ":" + std::to_string(line);
    if (column > 0) where += ":" + std::to_string(column);
    where += ": ";
    try {
      read_motion_csv(path, model_);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_EQ(e.column(), column) << e.what();
      EXPECT_TRUE(contains(e.what(), where)) << e.what() << "\nexpected location " << where;
      EXPECT_TRUE(contains(e.what(), fragment)) << e.what() << "\nexpected " << fragment;
    }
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

  TempDir dir_;
  std::string model_path_;
  Model model_;
};

TEST_F(motion_csv, ReadsColumnsInAnyOrderIntoModelOrder) {
  // Columns permuted, Windows line ends, trailing blanks, a byte-order mark, blank lines at the end.
  const std::string text =
      "\xEF\xBB\xBF"
      "elbow, time ,lift,shoulder  \r\n"
      "0.2,0,0,0.1\r\n"
      "0.3,0.1,0.01,0.2 \t\r\n"
      "0.35,0.2,+0.02,0.25\r\n"
      "0.4,0.3,3e-2,0.3\r\n"
      "\r\n  \n\n";
  const Motion m = read_motion_csv(write_motion(text), model_);
  ASSERT_EQ(m.time.size(), 4u);
  EXPECT_EQ(m.time, (std::vector<double>{0.0, 0.1, 0.2, 0.3}));
  ASSERT_EQ(m.q.rows(), 4);
  ASSERT_EQ(m.q.cols(), 3);
  EXPECT_EQ(m.q(1, model_.joint_index("lift")), 0.01);
  EXPECT_EQ(m.q(2, model_.joint_index("lift")), 0.02);
  EXPECT_EQ(m.q(3, model_.joint_index("lift")), 0.03);
  EXPECT_EQ(m.q(1, model_.joint_index("shoulder")), 0.2);
  EXPECT_EQ(m.q(3, model_.joint_index("elbow")), 0.4);
  EXPECT_FALSE(m.has_qd);
  EXPECT_FALSE(m.has_qdd);
  ASSERT_EQ(m.qd.rows(), 4);
  ASSERT_EQ(m.qdd.cols(), 3);
  // qd and qdd are the spline's derivatives at the samples.
  for (int j = 0; j < 3; ++j) {
    const Eigen::VectorXd col = m.q.col(j);
    const CubicSpline s(m.time, std::span<const double>(col.data(), 4));
    for (int i = 0; i < 4; ++i) {
      EXPECT_DOUBLE_EQ(m.qd(i, j), s.first_derivative(m.time[i]));
      EXPECT_DOUBLE_EQ(m.qdd(i, j), s.second_derivative(m.time[i]));
    }
  }
}

TEST_F(motion_csv, DerivativesOfACubicMotionAreExact) {
  std::string text = kTinyHeader;
  auto q = [](double t, int j) { return 0.1 * j + (0.5 - j) * t + 0.3 * t * t - (0.2 + j) * t * t * t; };
  const std::vector<double> times{0.0, 0.013, 0.05, 0.07, 0.12, 0.2};
  for (double t : times) text += fmt::format("{},{:.17g},{:.17g},{:.17g}\n", t, q(t, 0), q(t, 1), q(t, 2));
  const Motion m = read_motion_csv(write_motion(text), model_);
  for (std::size_t i = 0; i < times.size(); ++i)
    for (int j = 0; j < 3; ++j) {
      const double t = times[i];
      EXPECT_NEAR(m.qd(i, j), (0.5 - j) + 0.6 * t - 3 * (0.2 + j) * t * t, 1e-10);
      EXPECT_NEAR(m.qdd(i, j), 0.6 - 6 * (0.2 + j) * t, 1e-8);
    }
}

TEST_F(motion_csv, ReadsGivenVelocitiesAndAccelerations) {
  const Motion m = read_motion_csv(write_motion("time,lift,shoulder,elbow,qd_lift,qd_shoulder,qd_elbow,"
                                                "qdd_elbow,qdd_lift,qdd_shoulder\n"
                                                "0,1,2,3,4,5,6,7,8,9\n"
                                                "1,1.5,2.5,3.5,4.5,5.5,6.5,7.5,8.5,9.5\n"),
                                   model_);
  EXPECT_TRUE(m.has_qd);
  EXPECT_TRUE(m.has_qdd);
  const int lift = model_.joint_index("lift"), elbow = model_.joint_index("elbow");
  EXPECT_EQ(m.qd(0, lift), 4.0);
  EXPECT_EQ(m.qd(1, elbow), 6.5);
  EXPECT_EQ(m.qdd(0, elbow), 7.0);
  EXPECT_EQ(m.qdd(1, lift), 8.5);
}

TEST_F(motion_csv, AccelerationsFromGivenVelocitiesWhenOnlyThoseAreGiven) {
  const Motion m = read_motion_csv(write_motion("time,lift,shoulder,elbow,qd_lift,qd_shoulder,qd_elbow\n"
                                                "0,0,0,0,1,0,0\n0.5,0,0,0,2,0,0\n1,0,0,0,3,0,0\n"),
                                   model_);
  EXPECT_TRUE(m.has_qd);
  EXPECT_FALSE(m.has_qdd);
  // q is constant (its spline says q̇ = 0), but q̈ follows the given q̇ (slope 2), not q.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(m.qdd(i, model_.joint_index("lift")), 2.0, 1e-12);
}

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

TEST_F(motion_csv, FormatCsvRoundTripsEveryDoubleExactly) {
  const std::vector<double> values{0.1, 1.0 / 3.0, -0.0, 1e-300, 4.9406564584124654e-324, DBL_MAX,
                                   -2.5, std::numbers::pi * 1e10, 1e22, 123456789.123456789, -DBL_MIN, 7.0};
  Eigen::MatrixXd rows(3, 4);
  for (int i = 0; i < 12; ++i) rows(i / 4, i % 4) = values[i];
  const std::string text = format_csv({"a", "b", "c", "d"}, rows);
  const Table t = parse_table(text);
  EXPECT_EQ(t.header, (std::vector<std::string>{"a", "b", "c", "d"}));
  ASSERT_EQ(t.rows.size(), 3u);
  for (int i = 0; i < 12; ++i) {
    const double back = t.rows[i / 4][i % 4];
    EXPECT_EQ(back, values[i]) << i;
    EXPECT_EQ(std::signbit(back), std::signbit(values[i])) << i;
  }
  EXPECT_EQ(text.back(), '\n');
  Eigen::MatrixXd special(1, 2);
  special << std::nan(""), -HUGE_VAL;
  EXPECT_EQ(format_csv({"x", "y"}, special), "x,y\nnan,-inf\n");
  EXPECT_THROW(format_csv({"x"}, special), std::invalid_argument);
  EXPECT_THROW(format_csv({"x,1", "y"}, special), std::invalid_argument);
}

TEST_F(motion_csv, FormatCsvOutputReadsBackAsTheSameMotion) {
  Eigen::MatrixXd rows(5, 4);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 5; ++i) rows.row(i) << 0.1 * i + 0.01 * u(rng), u(rng), u(rng) * 1e-7, u(rng) * 1e5;
  const Motion m = read_motion_csv(write_motion(format_csv({"time", "lift", "shoulder", "elbow"}, rows)), model_);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(m.time[i], rows(i, 0));
    for (int j = 0; j < 3; ++j) EXPECT_EQ(m.q(i, j), rows(i, j + 1));
  }
}

// =============================================================================================
// Atomic output

TEST(motion_atomic_write, WritesAndReplacesLeavingNoTemporaryFile) {
  TempDir dir;
  const std::string p = dir / "out.csv";
  write_file_atomically(p, "first\n");
  EXPECT_EQ(read_text(p), "first\n");
  write_file_atomically(p, "second, longer contents\n");
  EXPECT_EQ(read_text(p), "second, longer contents\n");
  write_file_atomically(p, "");
  EXPECT_EQ(read_text(p), "");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.csv"});
}

TEST(motion_atomic_write, RelativePathInTheCurrentDirectory) {
  TempDir dir;
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  EXPECT_NO_THROW(write_file_atomically("rel.txt", "x"));
  fs::current_path(cwd);
  EXPECT_EQ(read_text(dir / "rel.txt"), "x");
}

TEST(motion_atomic_write, MissingDirectoryThrowsNamingPathAndReason) {
  TempDir dir;
  const std::string p = dir / "missing_dir/out.csv";
  try {
    write_file_atomically(p, "data");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), p)) << e.what();
    EXPECT_TRUE(contains(e.what(), "No such file or directory")) << e.what();
  }
  EXPECT_FALSE(fs::exists(p));
  EXPECT_TRUE(dir.entries().empty());
}

TEST(motion_atomic_write, FailedRenameLeavesTargetAndNoTemporary) {
  TempDir dir;
  const std::string p = dir / "target";
  fs::create_directory(p);  // a directory cannot be replaced by a file
  write_text(dir / "target/keep", "kept");
  EXPECT_THROW(write_file_atomically(p, "data"), std::runtime_error);
  EXPECT_TRUE(fs::is_directory(p));
  EXPECT_EQ(read_text(dir / "target/keep"), "kept");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"target"});
}

TEST(motion_atomic_write, FailedWriteMidwayLeavesThePreviousContents) {
  // Simulate a full disk: a 4 KiB file-size limit makes the write of 1 MiB fail (EFBIG) halfway.
  TempDir dir;
  const std::string p = dir / "result.csv";
  write_text(p, "previous contents\n");
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string error;
  try {
    write_file_atomically(p, std::string(1 << 20, 'x'));
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_TRUE(contains(error, p)) << error;
  EXPECT_TRUE(contains(error, "File too large")) << error;
  EXPECT_EQ(read_text(p), "previous contents\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"result.csv"});
}

TEST(motion_atomic_write, RejectsPathsWithoutAFileName) {
  EXPECT_THROW(write_file_atomically("", "x"), std::runtime_error);
  TempDir dir;
  EXPECT_THROW(write_file_atomically(dir.path().string() + "/", "x"), std::runtime_error);
}

// =============================================================================================
// The inverse-dynamics command

TEST(motion_inverse_dynamics, SampleMotionHeaderMatchesTheLowerBodyModel) {
  const Model model = load_model(lower_body_path());
  std::ifstream in(sample_motion_path());
  std::string header;
  std::getline(in, header);
  std::string expected = "time";
  for (const Joint& j : model.joints) expected += "," + j.name;
  EXPECT_EQ(header, expected);
  const Motion m = read_motion_csv(sample_motion_path(), model);
  ASSERT_EQ(m.time.size(), 121u);  // 1.2 s at 100 Hz
  EXPECT_EQ(m.time.front(), 0.0);
  EXPECT_NEAR(m.time.back(), 1.2, 1e-12);
  const int tx = model.joint_index("pelvis_tx");
  EXPECT_NEAR((m.q(120, tx) - m.q(0, tx)) / 1.2, 1.2, 0.05);  // walking speed ~1.2 m/s
  EXPECT_LE(m.q.col(model.joint_index("right_knee_flexion")).maxCoeff(), 1.0 + 1e-9);
  EXPECT_GE(m.q.col(model.joint_index("left_knee_flexion")).minCoeff(), 0.0);
  EXPECT_LE(m.q.col(model.joint_index("right_hip_flexion")).cwiseAbs().maxCoeff(), 0.4 + 1e-9);
  EXPECT_LE(m.q.col(model.joint_index("left_ankle_dorsiflexion")).cwiseAbs().maxCoeff(), 0.2 + 1e-9);
}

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
