#pragma once
/// @file output_checks.hpp
/// What a command checks about its outputs, so that it neither loses work nor damages its inputs:
///   - before any work: the output folder can be used (check_output_folder, check_output_file) and
///     no output would replace an input file (check_outputs_are_not_inputs), creating nothing;
///   - before it reports success: every number it writes is finite (first_non_finite_cell,
///     first_non_finite_number). A command that finds one writes its files anyway, for inspection,
///     and exits 1 naming the file, row and column.
/// The exit-status contract these serve: 0 success, 1 a check or solve failed (results kept),
/// 2 bad input (nothing written).

#include <cmath>
#include <cstddef>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace predyn {

/// Throws std::runtime_error naming `dir` unless it can be the output folder: an existing folder
/// this process may write into, or a path that does not exist yet whose nearest existing ancestor
/// is such a folder (so that creating it will work). Creates nothing. Writability is what access(2)
/// says, which for root is "yes" on any file system mounted read-write.
void check_output_folder(const std::string& dir);

/// Creates `dir` and its missing parents; throws std::runtime_error naming it when that fails or
/// the path is not a folder afterwards.
void create_output_folder(const std::string& dir);

/// Throws std::runtime_error naming `path` unless it can be written as a file: it is not a folder,
/// and its folder exists and is writable. Creates nothing.
void check_output_file(const std::string& path);

/// A file a command reads, what it is to the user ("problem", "motion", "posture", ...) and, for a
/// file that another one names, which.
struct InputFile {
  std::string path;
  std::string what;
  std::string named_in{};  ///< empty: given on the command line
};

/// True when `a` and `b` name the same file: the same file on disk (std::filesystem::equivalent:
/// through `.`/`..`, symbolic and hard links), or the same canonical path when either cannot be
/// examined.
bool same_file(const std::string& a, const std::string& b);

/// Throws std::runtime_error ("the output file 'out/summary.json' is the problem file
/// 'out/./summary.json': choose another --out") when an output would replace one of the inputs
/// (same_file). Inputs with an empty path are skipped.
void check_outputs_are_not_inputs(const std::vector<std::string>& outputs, const std::vector<InputFile>& inputs);

/// The YAML file `path` (an InputFile of kind `what`) and every file it names (kind "input", with
/// the file that names it): each string value that names an existing regular file, as an absolute
/// path or relative to the naming file's folder (how problem, stage, garment and hand files resolve
/// their paths), and in turn the files named by the YAML files among those (models, hand
/// descriptions). A file that is not valid YAML names nothing.
std::vector<InputFile> yaml_file_and_the_files_it_names(const std::string& path, const std::string& what);

/// The first cell of a written table that is not a finite number.
struct NonFiniteCell {
  std::size_t line = 0;  ///< 1-based line of the file
  std::size_t row = 0;   ///< 1-based data row below the line of column names
  std::string column;    ///< its column name ("column N" when the header is shorter)
  std::string text;      ///< the cell as written: "nan", "inf", "-inf", ...
};

/// Cells allowed to be non-finite by design (row 1-based, column name): true to accept.
using CellFilter = std::function<bool(std::size_t row, const std::string& column)>;

/// Scans table text whose line `header_line` (1-based) holds the column names, separated by
/// `separator`, and the following lines the rows. A cell is non-finite when the whole cell reads
/// as a number that is not finite (nan, inf, -inf, infinity in any case); text cells (names,
/// flags) are not numbers and pass. Lines before `header_line` (a .mot header) are not scanned.
std::optional<NonFiniteCell> first_non_finite_cell(std::string_view table, char separator = ',',
                                                   std::size_t header_line = 1, const CellFilter& allowed = {});

/// "<file>:<line>: column '<column>' (row <row>) is <text>, not a finite number".
std::string describe_non_finite(const std::string& file, const NonFiniteCell& cell);

/// The fields of one line split at `separator` (views into `line`; an empty field between two
/// separators is kept).
std::vector<std::string_view> split_fields(std::string_view line, char separator);

/// first_non_finite_cell on a table about to be written to `file`, described; nullopt when every
/// cell that must be finite is.
std::optional<std::string> non_finite_in_table(const std::string& file, std::string_view table, char separator = ',',
                                               std::size_t header_line = 1, const CellFilter& allowed = {});

/// The JSON pointer ("/stages/normal/objective"; "" for the document itself) of the first number in
/// `j` that is not finite, in document order; nullopt when all are. Pointers listed in `allowed` are skipped. A document
/// keeps such a number as a double until it is dumped, where it becomes null, so the check must
/// run before the dump. Works for any nlohmann::basic_json (no include needed here).
template <class Json>
std::optional<std::string> first_non_finite_number(const Json& j, const std::vector<std::string>& allowed = {},
                                                   const std::string& pointer = "") {
  for (const std::string& a : allowed)
    if (a == pointer) return std::nullopt;
  if (j.is_number_float()) {
    const double v = j.template get<double>();
    if (!std::isfinite(v)) return pointer;
    return std::nullopt;
  }
  auto escaped = [](const std::string& key) {
    std::string s;
    for (char c : key) {
      if (c == '~') s += "~0";
      else if (c == '/') s += "~1";
      else s += c;
    }
    return s;
  };
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (auto bad = first_non_finite_number(it.value(), allowed, pointer + "/" + escaped(it.key()))) return bad;
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      if (auto bad = first_non_finite_number(j[i], allowed, pointer + "/" + std::to_string(i))) return bad;
  }
  return std::nullopt;
}

/// first_non_finite_number on a document about to be written to `file`, described as
/// "<file>: <pointer> is not a finite number".
template <class Json>
std::optional<std::string> non_finite_in_json(const std::string& file, const Json& j,
                                              const std::vector<std::string>& allowed = {}) {
  if (auto bad = first_non_finite_number(j, allowed))
    return file + ": " + (bad->empty() ? std::string("the document") : *bad) + " is not a finite number";
  return std::nullopt;
}

/// A result about to be written is not finite where it must be. Thrown by writers whose signature
/// has no room for a report (they write the file first, so the result is kept); commands turn it
/// into exit status 1.
class NonFiniteOutput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace predyn
