// ForkedJob (problems/forked_job.hpp): the child's payload and stderr come back; an exception, a
// crash or an abandoned child end as "nothing" with the reason, never as a hang or a bad payload.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "problems/common/forked_job.hpp"

using predyn::ForkedJob;

TEST(ForkedJob, ReturnsThePayloadAndTheChildsStderr) {
  int parent_value = 41;
  ForkedJob job([&] {
    std::fprintf(stderr, "progress from the child\n");
    ++parent_value;  // the child's copy: the parent's stays 41
    return std::string("payload \0 with a zero byte", 26) + std::to_string(parent_value);
  });
  const std::optional<std::string> got = job.wait();
  ASSERT_TRUE(got.has_value()) << job.failure();
  EXPECT_EQ(*got, std::string("payload \0 with a zero byte", 26) + "42");
  EXPECT_EQ(job.captured_stderr(), "progress from the child\n");
  EXPECT_EQ(job.failure(), "");
  EXPECT_EQ(parent_value, 41);
  EXPECT_THROW(job.wait(), std::logic_error);
}

TEST(ForkedJob, ALargePayloadArrivesWhole) {
  ForkedJob job([] {
    std::string s(3 << 20, '\0');
    for (size_t i = 0; i < s.size(); ++i) s[i] = static_cast<char>(i * 7919 % 251);
    return s;
  });
  const std::optional<std::string> got = job.wait();
  ASSERT_TRUE(got.has_value()) << job.failure();
  ASSERT_EQ(got->size(), size_t{3} << 20);
  for (size_t i = 0; i < got->size(); i += 4099) ASSERT_EQ((*got)[i], static_cast<char>(i * 7919 % 251)) << i;
}

TEST(ForkedJob, AnExceptionInTheChildIsAFailureWithItsMessage) {
  ForkedJob job([]() -> std::string { throw std::invalid_argument("bad stage: step too long"); });
  EXPECT_FALSE(job.wait().has_value());
  EXPECT_EQ(job.failure(), "the work threw in the child");
  EXPECT_EQ(job.captured_stderr(), "bad stage: step too long\n");
}

TEST(ForkedJob, ACrashInTheChildIsAFailureNamingTheSignal) {
  ForkedJob job([]() -> std::string {
    std::abort();  // a crash (SIGSEGV would be caught by the sanitizers' handler and become an exit)
  });
  EXPECT_FALSE(job.wait().has_value());
  EXPECT_NE(job.failure().find("signal 6"), std::string::npos) << job.failure();
}

TEST(ForkedJob, AChildNotWaitedForIsKilledAndReaped) {
  const auto t0 = std::chrono::steady_clock::now();
  {
    ForkedJob job([] {
      ::sleep(60);
      return std::string("late");
    });
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  errno = 0;
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);  // no child left, not even a zombie
  EXPECT_EQ(errno, ECHILD);
}

TEST(ForkedJob, AChildPastTheTimeoutIsKilledAndReported) {
  ForkedJob job([] {
    std::fprintf(stderr, "started\n");
    ::sleep(60);
    return std::string("late");
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(job.wait(0.3).has_value());
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  EXPECT_NE(job.failure().find("still running after 0 s and was killed"), std::string::npos) << job.failure();
  EXPECT_EQ(job.captured_stderr(), "started\n");
  errno = 0;
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
  EXPECT_EQ(errno, ECHILD);
}
