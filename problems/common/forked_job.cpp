#include "problems/common/forked_job.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <exception>
#include <iostream>
#include <thread>

namespace predyn {

namespace {

bool write_all(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

std::string read_all(std::FILE* f) {
  std::string out;
  char buf[1 << 16];
  off_t offset = 0;
  for (;;) {
    const ssize_t n = ::pread(fileno(f), buf, sizeof buf, offset);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    out.append(buf, static_cast<size_t>(n));
    offset += n;
  }
  return out;
}

void kill_and_reap(pid_t pid) {
  ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
}

}  // namespace

ForkedJob::ForkedJob(const std::function<std::string()>& work) {
  payload_ = std::tmpfile();
  stderr_ = std::tmpfile();
  if (!payload_ || !stderr_) {
    failure_ = fmt::format("no temporary file for the child's output: {}", std::strerror(errno));
    return;
  }
  std::cout.flush();
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ < 0) {
    failure_ = fmt::format("fork failed: {}", std::strerror(errno));
    return;
  }
  if (pid_ > 0) return;
  // the child: its stderr goes to the file, its result to the other; _exit skips the destructors
  // of the copied state. It dies with the caller (also if that happened before this line).
  int code = 0;
  if (::prctl(PR_SET_PDEATHSIG, SIGKILL) < 0 || ::getppid() != parent) ::_exit(6);
  if (::dup2(fileno(stderr_), STDERR_FILENO) < 0) ::_exit(5);
  try {
    const std::string payload = work();
    code = write_all(fileno(payload_), payload.data(), payload.size()) ? 0 : 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    code = 3;
  } catch (...) {
    code = 3;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  ::_exit(code);
}

ForkedJob::~ForkedJob() {
  if (pid_ > 0 && !waited_) {
    kill_and_reap(pid_);
  }
  if (payload_) std::fclose(payload_);
  if (stderr_) std::fclose(stderr_);
}

std::optional<std::string> ForkedJob::wait(double timeout_seconds) {
  if (waited_) throw std::logic_error("ForkedJob::wait called twice");
  waited_ = true;
  if (pid_ <= 0) return std::nullopt;  // failure_ says why
  int status = 0;
  pid_t r;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
  for (;;) {  // poll: waitpid has no timeout, and the child is usually done by the time this runs
    r = ::waitpid(pid_, &status, WNOHANG);
    if (r != 0 && !(r < 0 && errno == EINTR)) break;
    if (std::chrono::steady_clock::now() >= deadline) {
      kill_and_reap(pid_);
      stderr_text_ = read_all(stderr_);
      failure_ = fmt::format("the child was still running after {:.0f} s and was killed", timeout_seconds);
      return std::nullopt;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (r < 0) {
    failure_ = fmt::format("waitpid failed: {}", std::strerror(errno));
    return std::nullopt;
  }
  stderr_text_ = read_all(stderr_);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return read_all(payload_);
  if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    failure_ = code == 3   ? "the work threw in the child"
               : code == 4 ? "the child could not write its result"
               : code == 6 ? "the child could not tie its life to the caller's"
                           : fmt::format("the child exited with status {}", code);
  } else if (WIFSIGNALED(status)) {
    failure_ = fmt::format("the child was killed by signal {} ({})", WTERMSIG(status), ::strsignal(WTERMSIG(status)));
  } else {
    failure_ = "the child ended abnormally";
  }
  return std::nullopt;
}

}  // namespace predyn
