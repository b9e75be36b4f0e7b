#pragma once
/// @file atomic_file.hpp
/// All-or-nothing file output: a reader of the target path sees either its previous contents or the
/// complete new contents, never a partial file (used for every result file: tau.csv, solution.csv,
/// summary.json, ...).

#include <string>

namespace predyn {

/// Writes `contents` to `path` atomically (POSIX).
///
/// The data goes to a uniquely named hidden temporary file in the target's directory (same file
/// system, so the final rename is atomic), is flushed to disk (fsync) and closed with every error
/// checked, and only then renamed over `path`. On any failure the temporary file is removed, `path`
/// is left exactly as it was (absent or with its previous contents), and std::runtime_error is
/// thrown naming `path` and the system's error text (e.g. "No such file or directory").
///
/// Notes: the new file gets the default permissions (0666 minus the umask), not those of a file it
/// replaces; a symbolic link at `path` is replaced by a regular file rather than followed; if the
/// process is killed mid-write, a stray `.<name>.tmp-*` file may remain but `path` is never partial.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace predyn
