#include "problems/common/data_paths.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <system_error>

#include "dynamics/input_error.hpp"

namespace predyn {

namespace {

/// The running program's folder (Linux: /proc/self/exe); empty when it cannot be read.
std::filesystem::path program_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path{} : exe.parent_path();
}

}  // namespace

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("PREDYN_DATA_DIR"); env != nullptr && *env != '\0') {
    const std::filesystem::path dir(env);
    if (!std::filesystem::is_directory(dir))
      throw InputError("PREDYN_DATA_DIR", 0, 0, fmt::format("'{}' is not a folder", dir.string()));
    return dir;
  }
  const std::filesystem::path beside = program_dir().parent_path() / "share" / "predyn";
  if (std::filesystem::is_directory(beside)) return beside;
  throw InputError(beside.string(), 0, 0, fmt::format("predyn's data folder was not found at '{}' (share/predyn beside the program's "
                                                      "folder); set PREDYN_DATA_DIR to the folder holding dynamics/models and problems/",
                                                      beside.string()));
}

std::string data_file(const std::string& relative) { return (data_dir() / relative).string(); }

}  // namespace predyn
