#include "problems/common/motion_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "dynamics/input_error.hpp"
#include "dynamics/input_file.hpp"

namespace predyn {

// ---------------------------------------------------------------------------------------------
// CubicSpline
//
// Unknowns: the knot second derivatives M_i. With h_i = t_{i+1} − t_i and slopes δ_i = (y_{i+1} − y_i)/h_i,
// C² continuity at interior knots i = 1..n−2 gives
//     h_{i−1} M_{i−1} + 2 (h_{i−1} + h_i) M_i + h_i M_{i+1} = 6 (δ_i − δ_{i−1}).
// Not-a-knot (y''' continuous at t_1 and t_{n−2}) eliminates the end unknowns:
//     M_0     = ((h_0 + h_1) M_1 − h_0 M_2) / h_1,
//     M_{n−1} = ((a + b) M_{n−2} − b M_{n−3}) / a,   a = h_{n−3}, b = h_{n−2},
// which leaves an (n−2)×(n−2) tridiagonal system in M_1..M_{n−2}. Its first row becomes
// [(h_0 + h_1)(h_0 + 2h_1)/h_1, (h_1² − h_0²)/h_1], its last [(a² − b²)/a, (a + b)(2a + b)/a]; every row
// stays strictly diagonally dominant for any positive spacing, so Thomas' algorithm needs no pivoting.

CubicSpline::CubicSpline(std::span<const double> t, std::span<const double> y)
    : t_(t.begin(), t.end()), y_(y.begin(), y.end()), m_(t.size(), 0.0) {
  const std::size_t n = t.size();
  if (y.size() != n)
    throw std::invalid_argument(fmt::format("CubicSpline: {} knots but {} values", n, y.size()));
  if (n < 2) throw std::invalid_argument(fmt::format("CubicSpline: needs at least 2 knots, got {}", n));
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(y[i]))
      throw std::invalid_argument(fmt::format("CubicSpline: non-finite knot or value at index {}", i));
    if (i > 0 && !(t[i] > t[i - 1]))
      throw std::invalid_argument(fmt::format("CubicSpline: knots not strictly increasing at index {}", i));
  }
  if (n == 2) return;  // straight line: M = 0

  std::vector<double> h(n - 1), slope(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = t[i + 1] - t[i];
    slope[i] = (y[i + 1] - y[i]) / h[i];
  }
  if (n == 3) {  // not-a-knot with one interior knot: the interpolating parabola, y'' constant
    const double m = 2.0 * (slope[1] - slope[0]) / (h[0] + h[1]);
    m_.assign(3, m);
    return;
  }

  const std::size_t k = n - 2;  // row r is the continuity equation at knot r + 1
  std::vector<double> lower(k), diag(k), upper(k), rhs(k);
  for (std::size_t r = 0; r < k; ++r) {
    lower[r] = h[r];
    diag[r] = 2.0 * (h[r] + h[r + 1]);
    upper[r] = h[r + 1];
    rhs[r] = 6.0 * (slope[r + 1] - slope[r]);
  }
  {
    const double h0 = h[0], h1 = h[1];
    diag[0] = (h0 + h1) * (h0 + 2.0 * h1) / h1;
    upper[0] = (h1 * h1 - h0 * h0) / h1;
    const double a = h[n - 3], b = h[n - 2];
    lower[k - 1] = (a * a - b * b) / a;
    diag[k - 1] = (a + b) * (2.0 * a + b) / a;
  }
  for (std::size_t r = 1; r < k; ++r) {  // forward elimination
    const double w = lower[r] / diag[r - 1];
    diag[r] -= w * upper[r - 1];
    rhs[r] -= w * rhs[r - 1];
  }
  m_[k] = rhs[k - 1] / diag[k - 1];  // back substitution into M_1..M_{n−2}
  for (std::size_t r = k - 1; r-- > 0;) m_[r + 1] = (rhs[r] - upper[r] * m_[r + 2]) / diag[r];
  m_[0] = ((h[0] + h[1]) * m_[1] - h[0] * m_[2]) / h[1];
  const double a = h[n - 3], b = h[n - 2];
  m_[n - 1] = ((a + b) * m_[n - 2] - b * m_[n - 3]) / a;
}

CubicSpline::Derivatives CubicSpline::evaluate(double t) const {
  if (t_.empty()) throw std::logic_error("CubicSpline::evaluate on a default-constructed spline");
  // Piece i covers [t_i, t_{i+1}); the first and last pieces also extend outwards.
  const auto it = std::upper_bound(t_.begin() + 1, t_.end() - 1, t);
  const std::size_t i = static_cast<std::size_t>(it - t_.begin()) - 1;
  const double h = t_[i + 1] - t_[i], u = t - t_[i], w = t_[i + 1] - t;
  const double mi = m_[i], mj = m_[i + 1];
  Derivatives d;
  d.value = (mi * w * w * w + mj * u * u * u) / (6.0 * h) + (y_[i] / h - mi * h / 6.0) * w +
            (y_[i + 1] / h - mj * h / 6.0) * u;
  d.first = (mj * u * u - mi * w * w) / (2.0 * h) + (y_[i + 1] - y_[i]) / h - (mj - mi) * h / 6.0;
  d.second = (mi * w + mj * u) / h;
  return d;
}

// ---------------------------------------------------------------------------------------------
// Motion CSV

namespace {

constexpr std::string_view kBlank = " \t\r\v\f";

// What a motion file may hold. Beyond these a value is corrupt, not a motion: a sample spacing of
// 1e-300 s or a q of 1e308 overflows the spline's derivatives and every torque comes out NaN.
constexpr double kMinTimeStep = 1e-6;   ///< s between two samples
constexpr double kMaxTime = 1e6;        ///< |t|, s
constexpr double kMaxJointValue = 1e6;  ///< |q|, |q̇|, |q̈| in the file (rad, m, per s, per s²)

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(kBlank);
  if (b == std::string_view::npos) return {};
  return s.substr(b, s.find_last_not_of(kBlank) - b + 1);
}

/// Splits one line (already without its '\n') at commas; fields are trimmed.
void split_fields(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

enum class Parsed { Number,
                    NotANumber,
                    OutOfRange };

/// Parses a whole field as one double (decimal or scientific notation, "nan" and "inf" included:
/// the caller rejects non-finite values with its own message).
Parsed parse_double(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') {  // from_chars rejects a leading '+'; accept one, not "+-1"
    s.remove_prefix(1);
    if (s.empty() || s.front() == '+' || s.front() == '-') return Parsed::NotANumber;
  }
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ptr != s.data() + s.size() || s.empty()) return Parsed::NotANumber;
  if (ec == std::errc::result_out_of_range) return Parsed::OutOfRange;
  return ec == std::errc() ? Parsed::Number : Parsed::NotANumber;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s.append(s.empty() ? "" : ", ").append(n);
  return s;
}

enum class Kind { Time,
                  Q,
                  Qd,
                  Qdd };
struct Column {
  Kind kind;
  int joint;  // −1 for time
};

class MotionParser {
 public:
  MotionParser(const std::string& path, const Model& model) : path_(path), model_(model) {}

  Motion parse(std::string_view text) {
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte-order mark (spreadsheets)
    split_lines(text);
    if (last_content_ < 0)
      fail(1, 1, "empty file: expected a header line 'time,<joint names>...' followed by at least 2 samples");
    parse_header();
    return parse_samples();
  }

 private:
  [[noreturn]] void fail(int line, int column, const std::string& msg) const {
    throw InputError(path_, line, column, msg);
  }

  void split_lines(std::string_view text) {
    std::size_t start = 0;
    while (start < text.size()) {
      const std::size_t nl = text.find('\n', start);
      const std::size_t end = nl == std::string_view::npos ? text.size() : nl;
      lines_.push_back(trim(text.substr(start, end - start)));
      if (!lines_.back().empty()) last_content_ = static_cast<int>(lines_.size()) - 1;
      start = end + 1;
    }
  }

  std::string column_name(std::size_t c) const { return std::string(header_[c]); }

  [[noreturn]] void unknown_column(int col, std::string_view name) const {
    std::string valid;
    const std::size_t shown = std::min<std::size_t>(4, model_.joints.size());
    for (std::size_t j = 0; j < shown; ++j) valid.append(j ? ", " : "").append(model_.joints[j].name);
    if (shown < model_.joints.size()) valid.append(fmt::format(", ... {} in all", model_.joints.size()));
    // Closest valid name (typos are the usual cause).
    std::string best;
    std::size_t best_d = std::string::npos;
    const std::size_t near = std::max<std::size_t>(2, name.size() / 4);  // a suggestion at most this far
    auto consider = [&](const std::string& cand) {
      // the distance is at least the difference in length: skip what cannot be near (a long junk
      // header would otherwise cost its length times every name's)
      const std::size_t gap = name.size() > cand.size() ? name.size() - cand.size() : cand.size() - name.size();
      if (gap > near) return;
      const std::size_t d = edit_distance(name, cand);
      if (d < best_d) best_d = d, best = cand;
    };
    consider("time");
    for (const Joint& j : model_.joints) {
      consider(j.name);
      consider("qd_" + j.name);
      consider("qdd_" + j.name);
    }
    const bool close = best_d <= near;
    fail(1, col, fmt::format("unknown column '{}': expected 'time', a joint name of model '{}' ({}), "
                             "qd_<joint> or qdd_<joint>{}",
                             name, model_.name, valid, close ? fmt::format("; did you mean '{}'?", best) : ""));
  }

  void parse_header() {
    const std::string_view line = lines_[0];
    if (line.empty()) fail(1, 1, "expected the header line 'time,<joint names>...' on line 1, found a blank line");
    split_fields(line, header_);
    if (double v; parse_double(header_[0], v) != Parsed::NotANumber)
      fail(1, 1, fmt::format("missing header line: expected 'time,<joint names>...' on line 1, found the number '{}'", header_[0]));
    if (header_.size() == 1 && line.find_first_of(";\t") != std::string_view::npos)
      fail(1, 1, "expected comma-separated column names ('time,<joint names>...'), found ';' or tab separators");

    const int nq = model_.nq;
    std::vector<int> first_q(nq, 0), first_qd(nq, 0), first_qdd(nq, 0);
    columns_.reserve(header_.size());
    for (std::size_t c = 0; c < header_.size(); ++c) {
      const int col = static_cast<int>(c) + 1;
      const std::string_view name = header_[c];
      if (name.empty())
        fail(1, col, "empty column name: expected 'time', a joint name, qd_<joint> or qdd_<joint>");
      Column k{Kind::Time, -1};
      int* first = &time_column_;
      if (name != "time") {
        // An exact joint name wins over the prefixes (a joint could be called "qd_x").
        int j = model_.joint_index(std::string(name));
        if (j >= 0) {
          k = {Kind::Q, j};
          first = &first_q[j];
        } else if (name.starts_with("qdd_") && (j = model_.joint_index(std::string(name.substr(4)))) >= 0) {
          k = {Kind::Qdd, j};
          first = &first_qdd[j];
        } else if (name.starts_with("qd_") && (j = model_.joint_index(std::string(name.substr(3)))) >= 0) {
          k = {Kind::Qd, j};
          first = &first_qd[j];
        } else {
          unknown_column(col, name);
        }
      }
      if (*first > 0) fail(1, col, fmt::format("duplicate column '{}' (first in column {})", name, *first));
      *first = col;
      columns_.push_back(k);
    }

    if (time_column_ == 0) fail(1, 0, "no 'time' column: expected a header line 'time,<joint names>...'");
    auto missing = [&](const std::vector<int>& first, const char* prefix) {
      std::vector<std::string> names;
      for (int j = 0; j < nq; ++j)
        if (first[j] == 0) names.push_back(prefix + model_.joints[j].name);
      return names;
    };
    if (const auto m = missing(first_q, ""); !m.empty())
      fail(1, 0, fmt::format("missing position column(s) {}: every joint of model '{}' needs one ({} joints)", joined(m), model_.name, nq));
    has_qd_ = std::any_of(first_qd.begin(), first_qd.end(), [](int c) { return c > 0; });
    has_qdd_ = std::any_of(first_qdd.begin(), first_qdd.end(), [](int c) { return c > 0; });
    if (const auto m = missing(first_qd, "qd_"); has_qd_ && !m.empty())
      fail(1, 0, fmt::format("missing column(s) {}: give qd_<joint> for every joint or for none "
                             "(absent velocities are derived from a cubic spline through q)",
                             joined(m)));
    if (const auto m = missing(first_qdd, "qdd_"); has_qdd_ && !m.empty())
      fail(1, 0, fmt::format("missing column(s) {}: give qdd_<joint> for every joint or for none "
                             "(absent accelerations are derived from a cubic spline)",
                             joined(m)));
  }

  Motion parse_samples() {
    const int nq = model_.nq;
    const std::size_t ncol = header_.size();
    const int last_line = last_content_ + 1;  // 1-based line of the last non-blank line
    Motion mo;
    mo.has_qd = has_qd_;
    mo.has_qdd = has_qdd_;
    std::vector<double> values;  // row-major, ncol per sample
    values.reserve(static_cast<std::size_t>(last_content_) * ncol);
    std::vector<std::string_view> fields;
    fields.reserve(ncol);
    int prev_time_line = 0;
    for (int li = 1; li <= last_content_; ++li) {
      const int line = li + 1;
      if (lines_[li].empty())
        fail(line, 1, fmt::format("blank line between samples: expected {} comma-separated numbers "
                                  "(blank lines are allowed only at the end of the file)",
                                  ncol));
      split_fields(lines_[li], fields);
      if (fields.size() != ncol)
        fail(line, static_cast<int>(std::min(fields.size(), ncol)) + 1,
             fmt::format("expected {} comma-separated fields as in the header, found {}", ncol, fields.size()));
      for (std::size_t c = 0; c < ncol; ++c) {
        const int col = static_cast<int>(c) + 1;
        double v = 0.0;
        const bool is_time = columns_[c].kind == Kind::Time;
        if (fields[c].empty())
          fail(line, col, fmt::format("expected a number in column '{}', found an empty field", column_name(c)));
        const Parsed p = parse_double(fields[c], v);
        if (p == Parsed::NotANumber)
          fail(line, col, fmt::format("expected a number in column '{}', found '{}'", column_name(c), fields[c]));
        if (p == Parsed::OutOfRange)
          fail(line, col, fmt::format("expected a finite number in column '{}', found '{}' (out of the range of a "
                                      "double)",
                                      column_name(c), fields[c]));
        if (!std::isfinite(v))
          fail(line, col, fmt::format("expected a finite number in column '{}', found '{}'", column_name(c), fields[c]));
        const double limit = is_time ? kMaxTime : kMaxJointValue;
        if (!(std::abs(v) <= limit))
          fail(line, col,
               fmt::format("expected a number in [-{:g}, {:g}]{} in column '{}', found '{}'", limit, limit,
                           is_time ? " s" : " (rad, m and their rates)", column_name(c), fields[c]));
        values.push_back(v);
      }
      const double t = values[values.size() - ncol + static_cast<std::size_t>(time_column_ - 1)];
      if (!mo.time.empty() && !(t > mo.time.back()))
        fail(line, time_column_, fmt::format("time must be strictly increasing: {} follows {} on line {}", fields[time_column_ - 1], mo.time.back(), prev_time_line));
      if (!mo.time.empty() && !(t - mo.time.back() >= kMinTimeStep))
        fail(line, time_column_,
             fmt::format("time step {:g} s after line {} is below {:g} s: samples this close make the derived "
                         "velocities and accelerations meaningless",
                         t - mo.time.back(), prev_time_line, kMinTimeStep));
      mo.time.push_back(t);
      prev_time_line = line;
    }
    const int n = static_cast<int>(mo.time.size());
    if (n < 2)
      fail(last_line + 1, 1, fmt::format("expected at least 2 samples after the header, found {} "
                                         "(the cubic spline through q(t) needs at least 2)",
                                         n));

    mo.q.resize(n, nq);
    if (has_qd_) mo.qd.resize(n, nq);
    if (has_qdd_) mo.qdd.resize(n, nq);
    for (int s = 0; s < n; ++s)
      for (std::size_t c = 0; c < ncol; ++c) {
        const Column& k = columns_[c];
        const double v = values[static_cast<std::size_t>(s) * ncol + c];
        if (k.kind == Kind::Q) mo.q(s, k.joint) = v;
        else if (k.kind == Kind::Qd) mo.qd(s, k.joint) = v;
        else if (k.kind == Kind::Qdd) mo.qdd(s, k.joint) = v;
      }
    derive_missing(mo);
    return mo;
  }

  /// Fills qd / qdd absent from the file from per-joint splines, evaluated at the samples.
  static void derive_missing(Motion& mo) {
    if (mo.has_qd && mo.has_qdd) return;
    const Eigen::Index n = mo.q.rows(), nq = mo.q.cols();
    if (!mo.has_qd) mo.qd.resize(n, nq);
    if (!mo.has_qdd) mo.qdd.resize(n, nq);
    const std::span<const double> t(mo.time);
    for (Eigen::Index j = 0; j < nq; ++j) {
      // Column-major storage: a column (one joint over time) is contiguous.
      if (!mo.has_qd) {
        const CubicSpline s(t, std::span<const double>(mo.q.col(j).data(), static_cast<std::size_t>(n)));
        for (Eigen::Index i = 0; i < n; ++i) {
          const auto d = s.evaluate(mo.time[static_cast<std::size_t>(i)]);
          mo.qd(i, j) = d.first;
          if (!mo.has_qdd) mo.qdd(i, j) = d.second;
        }
      } else {  // qd given, qdd not: differentiate the given velocities once
        const CubicSpline s(t, std::span<const double>(mo.qd.col(j).data(), static_cast<std::size_t>(n)));
        for (Eigen::Index i = 0; i < n; ++i) mo.qdd(i, j) = s.first_derivative(mo.time[static_cast<std::size_t>(i)]);
      }
    }
  }

  const std::string& path_;
  const Model& model_;
  std::vector<std::string_view> lines_;  // trimmed, into the file text
  int last_content_ = -1;                // index in lines_ of the last non-blank line
  std::vector<std::string_view> header_;
  std::vector<Column> columns_;
  int time_column_ = 0;  // 1-based, 0 = none
  bool has_qd_ = false, has_qdd_ = false;
};

}  // namespace

Motion read_motion_csv(const std::string& path, const Model& model) {
  const std::string text = read_input_file(path, "motion file");
  return MotionParser(path, model).parse(text);
}

std::string format_csv(const std::vector<std::string>& header, const Eigen::MatrixXd& rows) {
  if (static_cast<Eigen::Index>(header.size()) != rows.cols())
    throw std::invalid_argument(fmt::format("format_csv: {} header names for {} columns", header.size(), rows.cols()));
  std::string out;
  out.reserve(static_cast<std::size_t>(rows.size()) * 24 + header.size() * 16 + 1);
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c].find_first_of(",\r\n") != std::string::npos)
      throw std::invalid_argument(fmt::format("format_csv: column name '{}' contains a separator", header[c]));
    out.append(c ? "," : "").append(header[c]);
  }
  out.push_back('\n');
  auto it = std::back_inserter(out);
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    for (Eigen::Index c = 0; c < rows.cols(); ++c) {
      if (c) out.push_back(',');
      fmt::format_to(it, "{:.17g}", rows(r, c));
    }
    out.push_back('\n');
  }
  return out;
}

std::string opensim_mot(const Model& model, const std::string& file_name, const std::vector<double>& times,
                        const Eigen::MatrixXd& q) {
  std::string table;
  int rows = 0;
  double last = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!(times[i] > last)) continue;
    last = times[i];
    ++rows;
    table += fmt::format("{:.10g}", times[i]);
    for (int j = 0; j < model.nq; ++j) {
      const double v = q(static_cast<Eigen::Index>(i), j);
      table += fmt::format("\t{:.12g}", model.joints[j].type == JointType::Revolute ? v * 180.0 / std::numbers::pi : v);
    }
    table += "\n";
  }
  std::string out =
      fmt::format("{}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=yes\nendheader\ntime", file_name, rows, model.nq + 1);
  for (const Joint& j : model.joints) out += "\t" + j.name;
  return out + "\n" + table;
}

}  // namespace predyn
