#pragma once
/// @file yaml_reader.hpp
/// Checked access to yaml-cpp nodes, shared by every YAML loader (model, muscle, problem, walking,
/// hand and cloth files): each accessor either returns a value of the expected type or throws
/// predyn::InputError naming the file, the node's line and column (1-based) and what was expected.
/// Lives in dynamics/, the bottom layer, so that the model and muscle loaders can use it too.

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dynamics/input_error.hpp"

namespace predyn {

class YamlReader {
 public:
  /// How number() words a bad value. The loaders grew separately and their messages are part of
  /// their tested behaviour, so each keeps its own wording rather than one being forced on all.
  enum class NumberErrors {
    /// "expected a number, got 'x'" (also for NaN; "got a collection"), then "expected a finite
    /// number, got x" for ±infinity: problem, walking, hand and cloth files.
    problem_files,
    /// "expected a number, got 'x'" ("got 'a collection'"), then "expected a finite number, got x"
    /// for NaN and ±infinity: model files.
    model_files,
    /// One message, "expected a finite number, got 'x'" ("got 'a collection'"): muscle files.
    muscle_files,
  };

  explicit YamlReader(std::string file, NumberErrors number_errors = NumberErrors::problem_files)
      : file_(std::move(file)), number_errors_(number_errors) {}
  const std::string& file() const { return file_; }

  /// Throws InputError at n's position (line 0 when n has none, e.g. a missing key).
  [[noreturn]] void fail(const YAML::Node& n, const std::string& message) const;
  [[noreturn]] void fail_at(const YAML::Mark& m, const std::string& message) const;

  /// True when `n` is present (a defined, non-null node).
  static bool present(const YAML::Node& n) { return n.IsDefined() && !n.IsNull(); }

  /// Rejects keys of `map` not in `keys` (listing the valid ones); `map` must be a mapping.
  void allow_keys(const YAML::Node& map, const std::vector<std::string>& keys, const std::string& where) const;
  /// map[key], or InputError at `map` naming the missing field.
  YAML::Node require(const YAML::Node& map, const std::string& key, const std::string& where) const;
  /// map[key], or InputError at `map` when the key is absent; unlike require() a null value is
  /// returned, for the caller's type check to report (model and muscle files).
  YAML::Node require_key(const YAML::Node& map, const std::string& key, const std::string& where) const;

  std::string str(const YAML::Node& n, const std::string& what) const;
  bool boolean(const YAML::Node& n, const std::string& what) const;
  /// A finite number (messages as chosen by NumberErrors).
  double number(const YAML::Node& n, const std::string& what) const;
  /// A finite number > 0.
  double positive(const YAML::Node& n, const std::string& what) const;
  /// An angle: a number in radians, or a string "X deg"; `example` shows both forms in the error.
  double angle(const YAML::Node& n, const std::string& what,
               const std::string& example = "1.57 or \"90 deg\"") const;
  /// A list of exactly N numbers (angles if `angles`).
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const YAML::Node& n, const std::string& what, bool angles = false) const;
  /// A number where ±infinity (YAML `.inf`, `-.inf`) is allowed: bounds.
  double bound(const YAML::Node& n, const std::string& what) const;
  /// An integer in [lo, hi].
  int integer(const YAML::Node& n, const std::string& what, int lo, int hi) const;
  /// `size` numbers: a list of exactly `size`, or (if `broadcast`) one scalar repeated.
  Eigen::VectorXd vector(const YAML::Node& n, const std::string& what, int size, bool broadcast,
                         bool allow_infinite) const;
  /// A string or a list of strings.
  std::vector<std::string> strings(const YAML::Node& n, const std::string& what) const;
  /// Reads and parses the reader's file; a file that cannot be read says so, naming `what`
  /// ("walking stage file").
  YAML::Node parse_file(const std::string& what) const {
    std::ifstream in(file_);
    if (!in) throw InputError(file_, 0, 0, "cannot open the " + what + " for reading");
    std::stringstream ss;
    ss << in.rdbuf();
    return parse_document(ss.str());
  }
  /// Parses YAML text; a syntax error becomes an InputError at its position.
  YAML::Node parse_document(const std::string& text) const {
    try {
      return YAML::Load(text);
    } catch (const YAML::Exception& e) {
      fail_at(e.mark, "YAML syntax error: " + e.msg);
    }
  }

 private:
  std::string file_;
  NumberErrors number_errors_;
};

// ---------------------------------------------------------------------------------------------

inline void YamlReader::fail(const YAML::Node& n, const std::string& message) const {
  if (!n.IsDefined()) throw InputError(file_, 0, 0, message);  // zombie nodes have no mark
  fail_at(n.Mark(), message);
}

inline void YamlReader::fail_at(const YAML::Mark& m, const std::string& message) const {
  throw InputError(file_, m.line + 1, m.column + 1, message);
}

inline void YamlReader::allow_keys(const YAML::Node& map, const std::vector<std::string>& keys,
                                   const std::string& where) const {
  if (!map.IsMap()) fail(map, where + ": expected a mapping");
  std::vector<std::string> seen;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) fail(kv.first, where + ": expected a plain key");
    const std::string k = kv.first.Scalar();
    // yaml-cpp keeps duplicate keys and looks up the first: reject them instead of ignoring one
    for (const auto& s : seen)
      if (s == k) fail(kv.first, where + ": duplicate key '" + k + "'");
    seen.push_back(k);
    bool ok = false;
    for (const auto& a : keys) ok = ok || k == a;
    if (!ok) {
      std::string list;
      for (const auto& a : keys) list += (list.empty() ? "" : ", ") + a;
      fail(kv.first, where + ": unknown key '" + k + "' (expected one of: " + list + ")");
    }
  }
}

inline YAML::Node YamlReader::require(const YAML::Node& map, const std::string& key, const std::string& where) const {
  const YAML::Node n = map[key];
  if (!present(n)) fail(n.IsDefined() ? n : map, where + ": missing required field '" + key + "'");
  return n;
}

inline YAML::Node YamlReader::require_key(const YAML::Node& map, const std::string& key,
                                          const std::string& where) const {
  const YAML::Node n = map[key];
  if (!n) fail(map, where + ": missing required field '" + key + "'");
  return n;
}

inline std::string YamlReader::str(const YAML::Node& n, const std::string& what) const {
  if (!n.IsScalar()) fail(n, what + ": expected a string");
  return n.Scalar();
}

inline bool YamlReader::boolean(const YAML::Node& n, const std::string& what) const {
  bool b = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, b)) fail(n, what + ": expected true or false");
  return b;
}

inline double YamlReader::bound(const YAML::Node& n, const std::string& what) const {
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || std::isnan(v))
    fail(n, what + ": expected a number, got " + (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string("a collection")));
  return v;
}

inline double YamlReader::number(const YAML::Node& n, const std::string& what) const {
  if (number_errors_ == NumberErrors::problem_files) {
    const double v = bound(n, what);
    if (!std::isfinite(v)) fail(n, what + ": expected a finite number, got " + n.Scalar());
    return v;
  }
  const std::string got = "'" + (n.IsScalar() ? n.Scalar() : std::string("a collection")) + "'";
  double v = 0.0;
  const bool decoded = n.IsScalar() && YAML::convert<double>::decode(n, v);
  if (number_errors_ == NumberErrors::muscle_files) {
    if (!decoded || !std::isfinite(v)) fail(n, what + ": expected a finite number, got " + got);
    return v;
  }
  if (!decoded) fail(n, what + ": expected a number, got " + got);
  if (!std::isfinite(v)) fail(n, what + ": expected a finite number, got " + n.Scalar());
  return v;
}

inline double YamlReader::positive(const YAML::Node& n, const std::string& what) const {
  const double v = number(n, what);
  if (!(v > 0.0)) fail(n, fmt::format("{}: expected a number > 0, got {}", what, v));
  return v;
}

inline double YamlReader::angle(const YAML::Node& n, const std::string& what, const std::string& example) const {
  if (n.IsScalar()) {
    const std::string s = n.Scalar();
    const auto pos = s.find("deg");
    if (pos != std::string::npos && s.substr(pos) == "deg") {
      std::istringstream in(s.substr(0, pos));
      double v = 0.0;
      std::string rest;
      if ((in >> v) && !(in >> rest) && std::isfinite(v)) return v * M_PI / 180.0;
      fail(n, what + ": expected an angle such as " + example + ", got '" + s + "'");
    }
  }
  return number(n, what + " (radians, or a string \"X deg\")");
}

template <int N>
Eigen::Matrix<double, N, 1> YamlReader::vec(const YAML::Node& n, const std::string& what, bool angles) const {
  if (!n.IsSequence() || n.size() != N) fail(n, what + ": expected a list of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = angles ? angle(n[i], what) : number(n[i], what);
  return v;
}

inline int YamlReader::integer(const YAML::Node& n, const std::string& what, int lo, int hi) const {
  long long v = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v))
    fail(n, what + ": expected an integer, got " + (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string("a collection")));
  if (v < lo || v > hi)
    fail(n, what + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                std::to_string(v));
  return static_cast<int>(v);
}

inline Eigen::VectorXd YamlReader::vector(const YAML::Node& n, const std::string& what, int size, bool broadcast,
                                          bool allow_infinite) const {
  auto one = [&](const YAML::Node& e) { return allow_infinite ? bound(e, what) : number(e, what); };
  if (broadcast && n.IsScalar()) return Eigen::VectorXd::Constant(size, one(n));
  if (!n.IsSequence() || static_cast<int>(n.size()) != size)
    fail(n, what + ": expected a list of " + std::to_string(size) + (size == 1 ? " number" : " numbers") +
                (broadcast ? " (or one number for all)" : "") +
                (n.IsSequence() ? ", got " + std::to_string(n.size()) : std::string()));
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v[i] = one(n[i]);
  return v;
}

inline std::vector<std::string> YamlReader::strings(const YAML::Node& n, const std::string& what) const {
  if (n.IsScalar()) return {n.Scalar()};
  if (!n.IsSequence()) fail(n, what + ": expected a string or a list of strings");
  std::vector<std::string> out;
  for (const auto& e : n) out.push_back(str(e, what));
  return out;
}

}  // namespace predyn
