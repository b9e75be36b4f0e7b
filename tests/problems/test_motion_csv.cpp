// Motion files (problems/common/motion_csv.hpp): the cubic spline, reading motions, CSV output,
// atomic output files and the shipped sample motion. Suite names start with "motion" so that
// `ctest -R motion` selects them with the inverse-dynamics command's tests.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <sys/resource.h>

#include <cfloat>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynamics/model_io.hpp"
#include "problems/common/atomic_file.hpp"
#include "problems/common/motion_csv.hpp"
#include "support/motion_files.hpp"

using namespace predyn;
using namespace predyn::test_motion;
namespace fs = std::filesystem;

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
class motion_csv : public TinyModelTest {};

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
// The shipped sample motion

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
