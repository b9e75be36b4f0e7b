#include "problems/common/output_checks.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <set>
#include <system_error>

#include <fmt/format.h>

namespace predyn {
namespace {

namespace fs = std::filesystem;

/// access(2) for writing into and searching a folder: "" when allowed, else the system's reason.
std::string folder_write_error(const fs::path& dir) {
  if (::access(dir.c_str(), W_OK | X_OK) == 0) return "";
  return std::strerror(errno);
}

/// The nearest existing ancestor of an absolute, normalized path that does not exist.
fs::path nearest_existing_ancestor(const fs::path& p) {
  fs::path a = p;
  std::error_code ec;
  while (a.has_relative_path() && !fs::exists(fs::symlink_status(a, ec))) a = a.parent_path();
  return a;
}

/// Every string scalar of a YAML document, in document order.
void string_scalars(const YAML::Node& n, std::vector<std::string>& out) {
  if (n.IsScalar()) {
    out.push_back(n.Scalar());
  } else if (n.IsSequence()) {
    for (const YAML::Node& c : n) string_scalars(c, out);
  } else if (n.IsMap()) {
    for (const auto& kv : n) string_scalars(kv.second, out);
  }
}

bool is_yaml_name(const fs::path& p) {
  const std::string e = p.extension().string();
  return e == ".yaml" || e == ".yml";
}

/// True when the whole of `cell` (surrounding blanks aside) reads as a number that is not finite.
bool is_non_finite_number(std::string_view cell) {
  while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
  while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t' || cell.back() == '\r')) cell.remove_suffix(1);
  // A non-finite number is spelled with an n or an i ("nan", "inf"); anything else is finite or text.
  if (cell.find_first_of("nNiI") == std::string_view::npos) return false;
  if (!cell.empty() && cell.front() == '+') cell.remove_prefix(1);  // from_chars does not take a '+'
  double v = 0.0;
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  return ec == std::errc() && end == cell.data() + cell.size() && !std::isfinite(v);
}

}  // namespace

void check_output_folder(const std::string& dir) {
  if (dir.empty()) throw std::runtime_error("the output folder is an empty path");
  std::error_code ec;
  const fs::path p(dir);
  const fs::file_status st = fs::status(p, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st))
      throw std::runtime_error(fmt::format("the output folder '{}' exists and is not a folder: choose another --out", dir));
    if (const std::string why = folder_write_error(p); !why.empty())
      throw std::runtime_error(fmt::format("cannot write into the output folder '{}': {}", dir, why));
    return;
  }
  if (fs::exists(fs::symlink_status(p, ec)))
    throw std::runtime_error(fmt::format("the output folder '{}' is a broken symbolic link", dir));
  const fs::path absolute = fs::absolute(p, ec).lexically_normal();
  if (ec) throw std::runtime_error(fmt::format("cannot create the output folder '{}': {}", dir, ec.message()));
  const fs::path a = nearest_existing_ancestor(absolute);
  if (!fs::is_directory(a, ec))
    throw std::runtime_error(fmt::format("cannot create the output folder '{}': '{}' is not a folder", dir, a.string()));
  if (const std::string why = folder_write_error(a); !why.empty())
    throw std::runtime_error(fmt::format("cannot create the output folder '{}' in '{}': {}", dir, a.string(), why));
}

void create_output_folder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw std::runtime_error(
        fmt::format("cannot create the output folder '{}': {}", dir, ec ? ec.message() : "not a folder"));
}

void check_output_file(const std::string& path) {
  if (path.empty()) throw std::runtime_error("cannot write '': empty output path");
  const fs::path p(path);
  std::error_code ec;
  if (fs::is_directory(p, ec)) throw std::runtime_error(fmt::format("cannot write '{}': it is a folder", path));
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec))
    throw std::runtime_error(fmt::format("cannot write '{}': {} (its folder '{}' is missing)", path,
                                         std::generic_category().message(ENOENT), dir.string()));
  if (const std::string why = folder_write_error(dir); !why.empty())
    throw std::runtime_error(fmt::format("cannot write '{}': {}", path, why));
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::equivalent(a, b, ec) && !ec) return true;
  std::error_code ea, eb;
  const fs::path ca = fs::weakly_canonical(a, ea), cb = fs::weakly_canonical(b, eb);
  return !ea && !eb && ca == cb;
}

void check_outputs_are_not_inputs(const std::vector<std::string>& outputs, const std::vector<InputFile>& inputs) {
  for (const std::string& out : outputs)
    for (const InputFile& in : inputs)
      if (!in.path.empty() && same_file(out, in.path))
        throw std::runtime_error(fmt::format("the output file '{}' is the {} file '{}'{}: choose another --out", out,
                                             in.what, in.path,
                                             in.named_in.empty() ? "" : fmt::format(" (named in '{}')", in.named_in)));
}

std::vector<InputFile> yaml_file_and_the_files_it_names(const std::string& path, const std::string& what) {
  std::vector<InputFile> files{{path, what}};
  std::set<fs::path> seen;
  std::error_code ec;
  seen.insert(fs::weakly_canonical(path, ec));
  // breadth first over the YAML files named, each read once; bounded against pathological inputs
  for (std::size_t k = 0; k < files.size() && k < 64; ++k) {
    if (k > 0 && !is_yaml_name(files[k].path)) continue;
    std::vector<std::string> strings;
    try {
      string_scalars(YAML::LoadFile(files[k].path), strings);
    } catch (const std::exception&) {
      continue;  // not YAML (or unreadable): its own reader reports that
    }
    const fs::path base = fs::path(files[k].path).parent_path();
    for (const std::string& s : strings) {
      if (s.empty() || s.size() > 4096 || s.find('\n') != std::string::npos) continue;
      const fs::path p(s);
      const fs::path candidate = p.is_absolute() ? p : base / p;
      if (!fs::is_regular_file(candidate, ec)) continue;
      if (!seen.insert(fs::weakly_canonical(candidate, ec)).second) continue;
      files.push_back({candidate.lexically_normal().string(), "input", files[k].path});
    }
  }
  return files;
}

std::optional<NonFiniteCell> first_non_finite_cell(std::string_view table, char separator, std::size_t header_line,
                                                   const CellFilter& allowed) {
  std::vector<std::string> header;
  std::size_t line = 0, start = 0;
  while (start < table.size()) {
    const std::size_t end = std::min(table.find('\n', start), table.size());
    const std::string_view text = table.substr(start, end - start);
    start = end + 1;
    ++line;
    if (line < header_line) continue;
    if (line == header_line) {
      for (std::string_view h : split_fields(text, separator)) header.emplace_back(h);
      continue;
    }
    const std::vector<std::string_view> fields = split_fields(text, separator);
    for (std::size_t c = 0; c < fields.size(); ++c) {
      if (!is_non_finite_number(fields[c])) continue;
      const std::string column = c < header.size() ? header[c] : fmt::format("column {}", c + 1);
      const std::size_t row = line - header_line;
      if (allowed && allowed(row, column)) continue;
      return NonFiniteCell{line, row, column, std::string(fields[c])};
    }
  }
  return std::nullopt;
}

std::string describe_non_finite(const std::string& file, const NonFiniteCell& cell) {
  return fmt::format("{}:{}: column '{}' (row {}) is {}, not a finite number", file, cell.line, cell.column, cell.row,
                     cell.text);
}

std::optional<std::string> non_finite_in_table(const std::string& file, std::string_view table, char separator,
                                               std::size_t header_line, const CellFilter& allowed) {
  if (auto cell = first_non_finite_cell(table, separator, header_line, allowed)) return describe_non_finite(file, *cell);
  return std::nullopt;
}

std::vector<std::string_view> split_fields(std::string_view line, char separator) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t k = line.find(separator, start);
    fields.push_back(line.substr(start, k == std::string_view::npos ? std::string_view::npos : k - start));
    if (k == std::string_view::npos) return fields;
    start = k + 1;
  }
}

}  // namespace predyn
