#pragma once
/// @file motion_csv.hpp
/// Joint-space motions from CSV files, the cubic spline that differentiates them, and CSV output.
///
/// Motion file format (plain CSV, comma-separated, no quoting, no comment lines):
///   line 1      header: `time`, one column per joint of the model named exactly as the joint (its
///               position q: radians for revolute joints, metres for prismatic ones), optionally
///               `qd_<joint>` (rad/s or m/s) and `qdd_<joint>` (rad/s² or m/s²) columns. Columns may
///               come in any order. If any `qd_` column is present, every joint needs one; the same for
///               `qdd_`. Absent velocities/accelerations are derived from a cubic spline through q(t).
///   lines 2..   one sample per line, finite numbers, time in seconds strictly increasing; at least
///               2 samples. Trailing spaces/tabs and CR (Windows line ends) are ignored, and so are
///               blank lines at the end of the file (blank lines between samples are not allowed).
/// Example:
///   time,pelvis_tx,pelvis_ty,...,left_ankle_inversion
///   0,0,0,...,0.0125
///   0.01,0.012,0,...,0.0131

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "dynamics/model.hpp"

namespace predyn {

/// Interpolating cubic spline y(t) through knots (t_i, y_i) with not-a-knot end conditions (the third
/// derivative is continuous at the second and the second-to-last knot, as in MATLAB's `spline` and
/// SciPy's default `CubicSpline`). Not-a-knot rather than natural ends: it does not force y'' = 0 at
/// the ends — wrong for a motion that starts or ends accelerating — and it reproduces any cubic
/// polynomial exactly (values and all derivatives, any knot spacing) when there are >= 4 knots.
/// Fewer knots degenerate gracefully: 3 knots give the interpolating parabola, 2 the straight line.
///
/// Construction solves one diagonally dominant tridiagonal system for the knot second derivatives
/// (O(n), Thomas algorithm); evaluation finds the interval by binary search (O(log n)). Outside
/// [t_0, t_{n-1}] the first/last cubic piece is continued (extrapolation).
class CubicSpline {
 public:
  /// Value and first and second derivatives at one t (one interval search for all three).
  struct Derivatives {
    double value = 0.0, first = 0.0, second = 0.0;
  };

  CubicSpline() = default;
  /// Throws std::invalid_argument unless t and y have the same size >= 2, every entry is finite
  /// and t is strictly increasing.
  CubicSpline(std::span<const double> t, std::span<const double> y);

  double value(double t) const { return evaluate(t).value; }
  double first_derivative(double t) const { return evaluate(t).first; }
  double second_derivative(double t) const { return evaluate(t).second; }
  Derivatives evaluate(double t) const;

  std::size_t size() const { return t_.size(); }
  const std::vector<double>& knots() const { return t_; }
  /// y'' at every knot (the spline's defining unknowns).
  const std::vector<double>& knot_second_derivatives() const { return m_; }

 private:
  std::vector<double> t_, y_, m_;
};

/// A sampled joint-space motion. Rows are samples, columns the model's joints in model order
/// (model.joints[j] is column j), whatever the column order of the file.
struct Motion {
  std::vector<double> time;  ///< s, strictly increasing, size() == q.rows() >= 2
  Eigen::MatrixXd q, qd, qdd;
  /// Whether qd / qdd came from the file (true) or from the cubic spline (false). When only qd is
  /// given, qdd is the derivative of the spline through qd (not the second derivative of q's).
  bool has_qd = false, has_qdd = false;
};

/// Reads a motion file for `model` (format in the file comment above).
/// Throws predyn::InputError(path, line, column, message) on: unreadable file (line 0), empty file,
/// missing header, unknown column name (lists valid joint names and suggests the closest), duplicate
/// column, missing `time` or joint columns (names them; column 0), incomplete `qd_`/`qdd_` set, a row
/// with the wrong number of fields, a field that is not a finite number (NaN, inf, text, empty), time
/// not strictly increasing, fewer than 2 samples. `line` is the 1-based line number in the file and
/// `column` the 1-based field index (CSV column), not a character offset.
Motion read_motion_csv(const std::string& path, const Model& model);

/// CSV text: the header joined by commas, then one line per row of `rows`, every number printed
/// with 17 significant digits ("{:.17g}"), which round-trips doubles exactly; non-finite values
/// print as nan / inf / -inf. Lines end in '\n'. Throws std::invalid_argument if
/// header.size() != rows.cols().
std::string format_csv(const std::vector<std::string>& header, const Eigen::MatrixXd& rows);

/// A motion as an OpenSim motion file (.mot, Storage format): the file name, `version=1`, the row
/// and column counts, `inDegrees=yes` and `endheader`, then the tab-separated table of time and one
/// column a joint (revolute joints in degrees). Row i of `q` is the posture at times[i]; a row whose
/// time does not increase on the previous one is left out (OpenSim wants time strictly increasing).
/// The column names are on line 7.
std::string opensim_mot(const Model& model, const std::string& file_name, const std::vector<double>& times,
                        const Eigen::MatrixXd& q);

}  // namespace predyn
