#pragma once
/// @file data_paths.hpp
/// Where predyn's data lives: the shipped body models and task files, laid out as in the source tree
/// (dynamics/models/, problems/walking/, problems/hand/, problems/cloth/, problems/examples/,
/// problems/data/). No path is compiled in, so an installed or moved predyn finds its data:
///  1. the folder named by the environment variable PREDYN_DATA_DIR, when set;
///  2. otherwise share/predyn beside the running program's folder: <prefix>/bin/predyn reads
///     <prefix>/share/predyn (cmake --install lays it out so, and the build tree mirrors it).

#include <filesystem>
#include <string>

namespace predyn {

/// The data folder (see the file comment). Throws InputError when neither exists, naming both.
std::filesystem::path data_dir();

/// data_dir() / relative, as a string (the file itself is not checked: its reader reports a missing file).
std::string data_file(const std::string& relative);

}  // namespace predyn
