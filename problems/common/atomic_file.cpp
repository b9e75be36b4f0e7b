#include "problems/common/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace predyn {
namespace {

[[noreturn]] void fail(const std::string& path, const char* action, int err) {
  throw std::runtime_error(
      fmt::format("cannot write '{}': {} failed: {}", path, action, std::generic_category().message(err)));
}

/// Writes all of [data, data + size) to fd, retrying short writes and EINTR; returns 0 or errno.
int write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return 0;
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& contents) {
  namespace fs = std::filesystem;
  if (path.empty()) throw std::runtime_error("cannot write '': empty output path");
  const fs::path target(path);
  const std::string name = target.filename().string();
  if (name.empty() || name == "." || name == "..")
    throw std::runtime_error(fmt::format("cannot write '{}': the path names a directory, not a file", path));
  // Same directory as the target: rename(2) is atomic only within one file system.
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");

  // Unique name: pid (other processes) + counter (other threads/calls); O_EXCL guarantees that an
  // existing file is never reused, so retry on the unlikely collision with a stale file.
  static std::atomic<unsigned long> counter{0};
  std::string tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = (dir / fmt::format(".{}.tmp-{}-{}", name, static_cast<long>(::getpid()), counter++)).string();
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) fail(path, "creating a temporary file", errno);
  }
  if (fd < 0) fail(path, "creating a temporary file", EEXIST);

  // From here on every failure must remove the temporary file.
  auto abandon = [&](const char* action, int err) {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    fail(path, action, err);
  };
  if (const int err = write_all(fd, contents.data(), contents.size())) abandon("writing", err);
  // fsync before rename: otherwise a crash shortly after can leave the *renamed* file empty.
  if (::fsync(fd) != 0) abandon("flushing to disk", errno);
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0) abandon("closing", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) abandon("renaming the temporary file over it", errno);

  // Best effort: persist the directory entry too. The file is already complete and in place, so a
  // failure here (some file systems refuse fsync on directories) is not an error.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace predyn
