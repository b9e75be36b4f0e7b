#pragma once
// Garment files for the tests of the cloth task and of `predyn cloth`: the shipped sleeve as text,
// and edited texts written to temporary files.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace predyn::test_cloth {

/// problems/cloth/sleeve.yaml as text.
inline std::string sleeve_text() {
  std::ifstream in(std::string(PREDYN_SOURCE_DIR) + "/problems/cloth/sleeve.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Writes `text` to predyn_cloth_NAME.yaml in the temporary directory; returns its path.
inline std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("predyn_cloth_" + name + ".yaml");
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace predyn::test_cloth
