#include "dynamics/input_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>

#include "dynamics/input_error.hpp"

namespace predyn {
namespace {

/// "12.3 MiB (12897484 bytes)"
std::string size_text(unsigned long long bytes) {
  return fmt::format("{:.1f} MiB ({} bytes)", static_cast<double>(bytes) / (1024.0 * 1024.0), bytes);
}

std::string reason(int err) { return std::generic_category().message(err); }

/// What a file that is not a regular one is (a folder in the system's words, as reading one says).
std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return reason(EISDIR);
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a file";
}

/// Closes the descriptor on every path out of read_input_file.
struct Descriptor {
  int fd;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string read_input_file(const std::string& path, const std::string& what) {
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer. The type is checked
  // on the open descriptor (fstat), so the file cannot be swapped between the check and the read.
  Descriptor f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0) {
    const int err = errno;
    throw InputError(path, 0, 0, fmt::format("cannot open the {} for reading: {}", what, reason(err)));
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) {
    const int err = errno;
    throw InputError(path, 0, 0, fmt::format("cannot read the {}: {}", what, reason(err)));
  }
  if (!S_ISREG(st.st_mode))
    throw InputError(path, 0, 0,
                     fmt::format("cannot read the {}: not a regular file (a device, FIFO or folder): {}", what,
                                 kind_of(st.st_mode)));
  const auto size = static_cast<unsigned long long>(st.st_size);
  if (size > kMaxInputFileBytes)
    throw InputError(path, 0, 0,
                     fmt::format("cannot read the {}: it is {}, more than the limit of {} for an input file",
                                 what, size_text(size), size_text(kMaxInputFileBytes)));
  std::string text;
  text.reserve(static_cast<std::size_t>(size));
  char buf[1 << 16];
  while (true) {
    const ssize_t n = ::read(f.fd, buf, sizeof buf);
    if (n == 0) break;
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      throw InputError(path, 0, 0, fmt::format("cannot read the {}: {}", what, reason(err)));
    }
    // the file may grow while it is read: the limit holds for what is read, not only for fstat's size
    if (text.size() + static_cast<std::size_t>(n) > kMaxInputFileBytes)
      throw InputError(path, 0, 0,
                       fmt::format("cannot read the {}: it grew beyond the limit of {} for an input file while "
                                   "being read",
                                   what, size_text(kMaxInputFileBytes)));
    text.append(buf, static_cast<std::size_t>(n));
  }
  return text;
}

}  // namespace predyn
