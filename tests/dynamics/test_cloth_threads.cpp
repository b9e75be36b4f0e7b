// The garment's second thread (dynamics/cloth/helper_thread.hpp, SolverOptions::threads): the
// ordered pipeline hands every element over once and in order, exceptions from either thread reach
// the caller, a helper that the OS does not run leaves its work to the caller (the helper is held
// here in a signal handler, as a busy machine holds a thread it does not schedule), and a garment
// gives the same numbers to the bit on one thread and on two.
#include <gtest/gtest.h>
#include <pthread.h>
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <functional>
#include <mutex>
#include <numbers>
#include <thread>
#include <vector>

#include "dynamics/cloth/helper_thread.hpp"
#include "dynamics/cloth/mesh.hpp"
#include "dynamics/cloth/simulator.hpp"

using namespace predyn;
using namespace predyn::cloth;
using namespace std::chrono_literals;

namespace {

/// Polls `done` every 100 µs for up to `limit`; whether it became true.
template <class Done>
bool wait_for(Done&& done, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(100us);
  }
  return true;
}

/// Calls `on_timeout` on a thread of its own unless disarmed within `limit`: a wait that never
/// ends fails its test after a few seconds instead of hanging ctest.
class Watchdog {
 public:
  Watchdog(std::chrono::milliseconds limit, std::function<void()> on_timeout)
      : thread_([this, limit, on_timeout = std::move(on_timeout)] {
          std::unique_lock lock(mutex_);
          if (!disarmed_cv_.wait_for(lock, limit, [this] { return disarmed_; })) {
            fired_ = true;
            on_timeout();
          }
        }) {}
  ~Watchdog() {
    if (thread_.joinable()) disarm();
  }
  /// Whether it was disarmed in time.
  bool disarm() {
    {
      std::lock_guard lock(mutex_);
      disarmed_ = true;
    }
    disarmed_cv_.notify_one();
    thread_.join();
    return !fired_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable disarmed_cv_;
  bool disarmed_ = false, fired_ = false;
  std::thread thread_;
};

// A thread held inside a signal handler does nothing until released, like a thread that the OS
// does not schedule. The handler touches only lock-free atomics and nanosleep (async-signal-safe).
std::atomic<bool> g_hold{false}, g_held{false};

void hold_in_handler(int) {
  g_held.store(true);
  while (g_hold.load()) {
    const timespec ms{0, 1000000};
    nanosleep(&ms, nullptr);
  }
  g_held.store(false);
}

/// Holds `thread` in the handler from construction until release() or destruction.
class Held {
 public:
  explicit Held(pthread_t thread) {
    struct sigaction action {};
    action.sa_handler = hold_in_handler;
    sigemptyset(&action.sa_mask);
    sigaction(SIGUSR1, &action, &previous_);
    g_hold = true;
    pthread_kill(thread, SIGUSR1);
    held_ = wait_for([] { return g_held.load(); }, 5000ms);
  }
  ~Held() {
    release();
    wait_for([] { return !g_held.load(); }, 5000ms);
    sigaction(SIGUSR1, &previous_, nullptr);
  }
  Held(const Held&) = delete;
  Held& operator=(const Held&) = delete;
  bool held() const { return held_; }
  void release() { g_hold = false; }

 private:
  struct sigaction previous_ {};
  bool held_ = false;
};

/// Runs a fork_join whose part 0 waits (up to `limit`) until part 1 has started, so that part 1
/// runs on the helper; the pthread it ran on (the caller's if the helper did not come in time).
pthread_t thread_of_part1(HelperThread& helper, std::chrono::milliseconds limit = 5000ms) {
  std::atomic<bool> started{false};
  pthread_t thread = pthread_self();
  auto task = [&](int part) {
    if (part == 1) {
      thread = pthread_self();
      started = true;
    } else {
      wait_for([&] { return started.load(); }, limit);
    }
  };
  helper.fork_join(task);
  return thread;
}

}  // namespace

// Every element is computed once and consumed once, in order, with the results its kernel wrote
// — for counts below, at and above a batch and the ring, on the same pipeline again and again
// (the ring's flags must not leak from one run into the next), with the helper and without.
TEST(ClothThreads, TheOrderedPipelineConsumesEveryElementOnceInOrder) {
  HelperThread helper;
  OrderedPipeline<16, 8> pipeline;
  std::vector<long> ring(OrderedPipeline<16, 8>::slots);
  for (HelperThread* h : {&helper, static_cast<HelperThread*>(nullptr)})
    for (int count : {0, 1, 15, 16, 17, 128, 129, 1000, 5003, 1000}) {
      int next = 0;
      bool in_order = true;
      auto compute = [&](int k, int s) { ring[s] = 7L * k + 3; };
      auto consume = [&](int k, int s) {
        in_order = in_order && k == next && ring[s] == 7L * k + 3;
        ++next;
      };
      pipeline.run(h, count, compute, consume);
      EXPECT_TRUE(in_order) << "count " << count;
      EXPECT_EQ(next, count);
    }
}

// An exception on either thread reaches the caller once both parts have ended, and the helper
// and the pipeline work again afterwards (no thread left waiting). The helper does not rest: the
// test needs it to take part.
TEST(ClothThreads, AnExceptionOnEitherThreadReachesTheCaller) {
  HelperThread helper(/*rest_when_late=*/false);
  for (int thrower : {0, 1}) {
    auto task = [&](int part) {
      if (part == thrower) throw std::runtime_error("part " + std::to_string(part));
    };
    EXPECT_THROW(helper.fork_join(task), std::runtime_error) << "part " << thrower;
  }
  OrderedPipeline<16, 8> pipeline;
  std::vector<int> ring(OrderedPipeline<16, 8>::slots);
  auto compute = [&](int k, int s) { ring[s] = k; };
  int consumed = 0;
  auto failing = [&](int k, int s) {
    if (k == 300) throw std::runtime_error("consume");
    consumed += ring[s] == k;
  };
  EXPECT_THROW(pipeline.run(&helper, 1000, compute, failing), std::runtime_error);
  EXPECT_EQ(consumed, 300);
  auto counting = [&](int k, int s) { consumed += ring[s] == k; };
  consumed = 0;
  pipeline.run(&helper, 1000, compute, counting);
  EXPECT_EQ(consumed, 1000);
  // a kernel that throws on the helper: the caller's kernels wait (up to 2 s) until it has, so
  // that the helper surely takes part; the caller must then stop waiting for the helper's batch
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<bool> thrown{false};
  auto throwing_on_helper = [&](int k, int s) {
    if (std::this_thread::get_id() != caller) {
      thrown = true;
      throw std::runtime_error("helper kernel");
    }
    for (int w = 0; w < 2000 && !thrown; ++w) std::this_thread::sleep_for(1ms);
    ring[s] = k;
  };
  Watchdog watchdog(20000ms, [] {  // a hang fails here at once, not at ctest's timeout
    std::fprintf(stderr, "the pipeline hung after its helper threw\n");
    std::abort();
  });
  EXPECT_THROW(pipeline.run(&helper, 1000, throwing_on_helper, counting), std::runtime_error);
  watchdog.disarm();
  EXPECT_TRUE(thrown);
  consumed = 0;
  pipeline.run(&helper, 1000, compute, counting);
  EXPECT_EQ(consumed, 1000);
}

// A helper that the OS does not run (held in a signal handler from before the calls are posted)
// delays nothing: the caller runs the fork_join's part 1, every chunk of the loop and every batch
// of the pipeline itself, with each index and element once and the sums in order. A caller that
// waited for the helper instead would wait until the watchdog releases it (5 s) and fail. Once
// released, the helper takes part again.
TEST(ClothThreads, AHelperTheOsDoesNotRunLeavesItsWorkToTheCaller) {
  HelperThread helper(/*rest_when_late=*/false);
  const pthread_t helper_thread = thread_of_part1(helper);
  ASSERT_FALSE(pthread_equal(helper_thread, pthread_self())) << "the helper never started part 1";
  const std::thread::id caller = std::this_thread::get_id();
  int part_runs[2] = {0, 0};
  bool part1_on_caller = false;
  std::vector<int> index_runs(1000, 0);
  int next = 0;
  bool in_order = true;
  {
    Held held(helper_thread);
    ASSERT_TRUE(held.held());
    Watchdog watchdog(5000ms, [&] {
      std::fprintf(stderr, "the caller waited for a helper that the OS does not run\n");
      held.release();
    });
    auto task = [&](int part) {
      ++part_runs[part];
      if (part == 1) part1_on_caller = std::this_thread::get_id() == caller;
    };
    helper.fork_join(task);
    for_each_in_halves(&helper, 1000, [&](int i) { ++index_runs[i]; });
    OrderedPipeline<16, 8> pipeline;
    std::vector<long> ring(OrderedPipeline<16, 8>::slots);
    auto compute = [&](int k, int s) { ring[s] = 7L * k + 3; };
    auto consume = [&](int k, int s) {
      in_order = in_order && k == next && ring[s] == 7L * k + 3;
      ++next;
    };
    pipeline.run(&helper, 1000, compute, consume);
    EXPECT_TRUE(watchdog.disarm()) << "waited for the held helper";
  }
  EXPECT_EQ(part_runs[0], 1);
  EXPECT_EQ(part_runs[1], 1);
  EXPECT_TRUE(part1_on_caller);
  EXPECT_EQ(std::count(index_runs.begin(), index_runs.end(), 1), 1000);
  EXPECT_TRUE(in_order);
  EXPECT_EQ(next, 1000);
  EXPECT_FALSE(pthread_equal(thread_of_part1(helper), pthread_self())) << "the helper did not come back";
}

// A helper descheduled in the middle of a chunk (here: its first index takes 200 ms) holds only
// that chunk: the caller runs every other chunk, its own and the helper's. (Two fixed halves
// would leave half the indices to the helper.)
TEST(ClothThreads, AHelperStuckInAChunkLeavesTheOtherChunksToTheCaller) {
  HelperThread helper(/*rest_when_late=*/false);
  const int count = 1000;
  std::vector<int> runs(count, 0);
  std::atomic<int> on_helper{0};
  std::atomic<bool> helper_started{false};
  const std::thread::id caller = std::this_thread::get_id();
  for_each_in_halves(&helper, count, [&](int i) {
    ++runs[i];
    if (std::this_thread::get_id() != caller) {
      if (on_helper++ == 0) {
        helper_started = true;
        std::this_thread::sleep_for(200ms);
      }
    } else if (i == 0) {
      wait_for([&] { return helper_started.load(); }, 5000ms);  // the helper surely takes part
    }
  });
  EXPECT_TRUE(helper_started);
  EXPECT_EQ(std::count(runs.begin(), runs.end(), 1), count);
  EXPECT_GE(on_helper, 1);
  EXPECT_LE(on_helper, count / 16) << "indices the caller left to the stuck helper";
}

// A helper that was late rests (the caller runs the calls alone) and takes part again once the
// OS runs it: within a rest (at most a second) and one more call.
TEST(ClothThreads, AHelperThatWasLateTakesPartAgain) {
  HelperThread helper;  // rests when late
  const pthread_t helper_thread = thread_of_part1(helper);
  ASSERT_FALSE(pthread_equal(helper_thread, pthread_self())) << "the helper never started part 1";
  {
    Held held(helper_thread);
    ASSERT_TRUE(held.held());
    Watchdog watchdog(5000ms, [&] {
      std::fprintf(stderr, "the caller waited for a helper that the OS does not run\n");
      held.release();
    });
    std::vector<int> runs(100, 0);
    const auto end = std::chrono::steady_clock::now() + 20ms;  // several times HelperThread::kLate
    while (std::chrono::steady_clock::now() < end) {
      for_each_in_halves(&helper, 100, [&](int i) { ++runs[i]; });
      std::this_thread::sleep_for(100us);
    }
    EXPECT_TRUE(watchdog.disarm()) << "waited for the held helper";
    EXPECT_EQ(std::count(runs.begin(), runs.end(), runs[0]), 100);
  }
  bool came_back = false;
  for (const auto end = std::chrono::steady_clock::now() + 10s; !came_back && std::chrono::steady_clock::now() < end;)
    came_back = !pthread_equal(thread_of_part1(helper, 200ms), pthread_self());
  EXPECT_TRUE(came_back);
}

namespace {

/// The small sleeve of test_cloth.cpp: a 12 × 8 tube (R = 0.06 m) on the study's two arm
/// ellipsoids (elbow at the origin, gravity −y), its shoulder ring held on its plane.
ClothModel small_sleeve() {
  const int around = 12, rings = 8;
  ClothModel model;
  model.mesh = make_tube(Vec3(-0.3, 0, 0), Vec3::UnitX(), Vec3::UnitY(), 0.06, 0.5, around, rings);
  model.bodies.push_back({"upper_arm", Vec3(0.1485, 0.050, 0.050), RigidPose{Eigen::Matrix3d::Identity(), Vec3(-0.1335, 0, 0)}});
  model.bodies.push_back({"forearm", Vec3(0.1420, 0.043, 0.040), RigidPose{Eigen::Matrix3d::Identity(), Vec3(0.1270, 0, 0)}});
  model.gravity = Vec3(0, -9.81, 0);
  model.constraints.assign(model.mesh.num_nodes(), NodeConstraint{});
  for (int i = 0; i < around; ++i) {
    model.constraints[tube_node(around, 0, i)].rule = NodeRule::in_plane;
    model.constraints[tube_node(around, 0, i)].normal = Vec3::UnitX();
  }
  model.contact.friction = 0.5;
  model.solver.force_tolerance = 1e-6;
  model.solver.max_step_length = 0.005;
  model.solver.max_newton_iterations = 200;
  return model;
}

}  // namespace

// The same sleeve on one thread and on two gives the same numbers to the bit: the kernels are
// summed in element order either way, and the CG product sums each row in one order.
TEST(ClothThreads, TwoThreadsGiveTheSameNumbersToTheBit) {
  auto run = [](int threads) {
    ClothModel model = small_sleeve();
    // the forearm flexes to 20° over 1 s
    model.motions.push_back({1, Vec3::Zero(), Vec3::UnitZ(), {0.0, 1.0}, {0.0, 20.0 * std::numbers::pi / 180}});
    model.solver.threads = threads;
    model.solver.krylov_iterations = 10;  // the row-gather product too
    model.solver.factorization = Factorization::supernodal;
    ClothSimulator sim(model);
    std::vector<double> torques;
    for (int k = 0; k < 6; ++k) sim.step_to(0.0);
    for (int k = 1; k <= 8; ++k) {
      sim.step_to(0.125 * k);
      torques.push_back(sim.resisting_torque(1, Vec3::Zero(), Vec3::UnitZ()));
    }
    return std::pair{Mat3X(sim.positions()), torques};
  };
  const auto [x1, t1] = run(1);
  const auto [x2, t2] = run(2);
  EXPECT_EQ((x1 - x2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(t1, t2);
  EXPECT_GT(std::abs(t1.back()), 1e-4);  // the forearm did move the sleeve
  ClothModel bad = small_sleeve();
  bad.solver.threads = 3;
  EXPECT_THROW(ClothSimulator{bad}, std::invalid_argument);
}
