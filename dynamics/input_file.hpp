#pragma once
/// @file input_file.hpp
/// Reading an input file whole, for every file reader (model, muscle and hand files, problem and
/// stage files, garment files, motion CSVs, passive-torque files): only a regular file is read, at
/// most kMaxInputFileBytes of it, so that a device (/dev/zero, /dev/urandom), a FIFO or a folder
/// gives an error at once instead of blocking or filling the memory.

#include <cstddef>
#include <string>

namespace predyn {

/// The largest input file read, in bytes (64 MiB: far above any model, problem or motion file).
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{64} << 20;

/// The bytes of the file at `path`. Throws InputError(path, 0, 0, …) naming `what` (e.g. "model
/// file") when the file cannot be opened (with the system's reason), is not a regular file (a
/// device, FIFO or folder), is larger than kMaxInputFileBytes (naming its size and the limit) or
/// cannot be read.
std::string read_input_file(const std::string& path, const std::string& what);

}  // namespace predyn
