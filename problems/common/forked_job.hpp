#pragma once
/// @file forked_job.hpp
/// A function run in a forked child process while the caller goes on: how predyn puts two Ipopt
/// solves on two cores. Threads cannot do it: Debian's Ipopt solves with the sequential MUMPS,
/// whose MPI stand-in and Fortran modules are process-global, so two solves must not overlap in
/// one process.
///
/// The child runs the function on a copy of the caller's memory and sends back the bytes it
/// returns; what it writes to stderr meanwhile (e.g. solver progress lines) is kept for the caller
/// to print, so that two progress tables do not interleave. Anything that goes wrong in the child
/// (an exception, a crash, fork itself failing) makes wait() return nothing and failure() say
/// why: the caller then does the work itself, which reproduces the error where it can be
/// reported. Linux/glibc only; the child ends with _exit, running no destructors of the copied
/// state (whose threads do not exist in it), and is killed should the caller die first.

#include <sys/types.h>

#include <cstdio>
#include <functional>
#include <optional>
#include <string>

namespace predyn {

class ForkedJob {
 public:
  /// Forks and runs `work` in the child. Flushes stdout and stderr first (their buffers would
  /// otherwise be written twice).
  explicit ForkedJob(const std::function<std::string()>& work);
  ForkedJob(const ForkedJob&) = delete;
  ForkedJob& operator=(const ForkedJob&) = delete;
  /// A child not waited for is killed: the caller is leaving (an exception) and won't use it.
  ~ForkedJob();

  /// Waits for the child, at most `timeout_seconds` (then it is killed). Its payload when it
  /// returned normally, else nothing (see failure()). Call once.
  std::optional<std::string> wait(double timeout_seconds = 1e9);
  /// What the child wrote to stderr (available after wait()).
  const std::string& captured_stderr() const { return stderr_text_; }
  /// Why wait() returned nothing ("" when it did not).
  const std::string& failure() const { return failure_; }
  /// For a caller that finds the payload unusable: the reason failure() gives from now on.
  void set_failure(std::string why) { failure_ = std::move(why); }

 private:
  pid_t pid_ = -1;
  std::FILE* payload_ = nullptr;  // unlinked temporary files shared with the child
  std::FILE* stderr_ = nullptr;
  bool waited_ = false;
  std::string stderr_text_, failure_;
};

}  // namespace predyn
