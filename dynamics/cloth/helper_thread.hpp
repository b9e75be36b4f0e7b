#pragma once
/// A second thread for the garment's evaluations: two-way fork–join without allocation per call,
/// and an ordered pipeline in which both threads compute element kernels while the caller adds
/// them up in element order — so a run gives the same numbers to the bit with one thread or two.
#include <algorithm>
#include <array>
#include <atomic>
#include <exception>
#include <thread>
#include <utility>

namespace predyn::cloth {

/// Spins briefly, then sleeps on the atomic (futex), until `flag` differs from `old`. The spin
/// covers the usual wait inside one evaluation (microseconds); the sleep keeps an idle helper from
/// taking a core from other jobs on a 2-core machine.
template <class T>
void wait_while_equal(const std::atomic<T>& flag, T old) {
  for (int k = 0; k < 4000; ++k) {
    if (flag.load(std::memory_order_acquire) != old) return;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  while (flag.load(std::memory_order_acquire) == old) flag.wait(old, std::memory_order_acquire);
}

class HelperThread {
 public:
  HelperThread() : thread_([this] { loop(); }) {}
  ~HelperThread() {
    stop_.store(true, std::memory_order_release);
    posted_.fetch_add(1, std::memory_order_acq_rel);
    posted_.notify_one();
    thread_.join();
  }
  HelperThread(const HelperThread&) = delete;
  HelperThread& operator=(const HelperThread&) = delete;

  /// Runs task(1) on the helper and task(0) on the caller and returns when both have returned.
  /// An exception from either part is rethrown here, after both parts have ended (the helper's,
  /// if both threw). One caller at a time, and not from inside a task (not reentrant).
  template <class Task>
  void fork_join(Task& task) {
    fn_ = [](void* c, int part) { (*static_cast<Task*>(c))(part); };
    ctx_ = &task;
    const unsigned generation = posted_.fetch_add(1, std::memory_order_acq_rel) + 1;
    posted_.notify_one();
    std::exception_ptr caller_error;
    try {
      fn_(ctx_, 0);
    } catch (...) {
      caller_error = std::current_exception();
    }
    for (unsigned seen = finished_.load(std::memory_order_acquire); seen != generation;
         seen = finished_.load(std::memory_order_acquire))
      wait_while_equal(finished_, seen);
    if (helper_error_) std::rethrow_exception(std::exchange(helper_error_, nullptr));
    if (caller_error) std::rethrow_exception(caller_error);
  }

 private:
  void loop() {
    unsigned seen = 0;
    for (;;) {
      wait_while_equal(posted_, seen);
      seen = posted_.load(std::memory_order_acquire);
      if (stop_.load(std::memory_order_acquire)) return;
      try {
        fn_(ctx_, 1);
      } catch (...) {
        helper_error_ = std::current_exception();
      }
      finished_.store(seen, std::memory_order_release);
      finished_.notify_one();
    }
  }

  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  std::exception_ptr helper_error_;  // written by the helper before `finished_`, read after it
  std::atomic<unsigned> posted_{0}, finished_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: starts after the flags exist
};

/// Calls per_index(i) for i in [0, count): the first half on the caller, the second on the helper
/// (both halves on the caller without one). For loops whose iterations write disjoint data.
template <class PerIndex>
void for_each_in_halves(HelperThread* helper, int count, PerIndex&& per_index) {
  const int half = count / 2;
  auto part = [&](int p) {
    for (int i = p == 0 ? 0 : half, end = p == 0 ? half : count; i < end; ++i) per_index(i);
  };
  if (helper) {
    helper->fork_join(part);
  } else {
    part(0);
    part(1);
  }
}

/// Runs `count` element kernels on the caller and, if there is one, the helper, and hands their
/// results to `consume` on the caller in element order (k = 0, 1, …).
///   compute(k, slot): element k's kernel, writing its results into ring slot `slot` only;
///   consume(k, slot): adds slot's results into the shared sums (gradient, Hessian values, energy).
/// Batches of `kBatch` elements are claimed from a shared counter and computed into a ring of
/// `kRingBatches` batches; a batch's slots are reused once the caller has consumed it. The ring
/// (`kBatch × kRingBatches` slots) belongs to the caller, sized to stay in the cache.
template <int kBatch, int kRingBatches>
class OrderedPipeline {
 public:
  static constexpr int slots = kBatch * kRingBatches;

  template <class Compute, class Consume>
  void run(HelperThread* helper, int count, Compute& compute, Consume& consume) {
    if (count <= 0) return;
    if (!helper) {  // one thread: the same kernels and the same order of sums
      for (int k = 0; k < count; ++k) {
        compute(k, k % slots);
        consume(k, k % slots);
      }
      return;
    }
    batches_ = (count + kBatch - 1) / kBatch;
    count_ = count;
    abort_.store(false, std::memory_order_relaxed);
    next_.store(0, std::memory_order_relaxed);
    consumed_.store(0, std::memory_order_relaxed);
    for (auto& r : ready_) r.store(-1, std::memory_order_relaxed);
    auto compute_batch = [&](int b) {
      const int first = b * kBatch, last = std::min(count_, first + kBatch);
      for (int k = first; k < last; ++k) compute(k, k % slots);
      ready_[b % kRingBatches].store(b, std::memory_order_release);
    };
    auto task = [&](int part) {
      try {
        if (part == 1) helper_part(compute_batch);
        else caller_part(compute_batch, consume);
      } catch (...) {  // the other thread stops waiting for batches that will never come
        abort_.store(true, std::memory_order_release);
        throw;
      }
    };
    helper->fork_join(task);  // publishes the resets above to the helper
  }

 private:
  /// The helper: claim and compute batches until every batch is taken.
  template <class ComputeBatch>
  void helper_part(ComputeBatch& compute_batch) {
    for (int b = next_.fetch_add(1, std::memory_order_relaxed); b < batches_;
         b = next_.fetch_add(1, std::memory_order_relaxed)) {
      for (int spins = 0; b >= consumed_.load(std::memory_order_acquire) + kRingBatches;) {
        if (abort_.load(std::memory_order_acquire)) return;
        pause(spins);
      }
      if (abort_.load(std::memory_order_acquire)) return;
      compute_batch(b);
    }
  }

  /// The caller: consume the batches in order; compute a claimed one when its ring place is free.
  template <class ComputeBatch, class Consume>
  void caller_part(ComputeBatch& compute_batch, Consume& consume) {
    int pending = -1, spins = 0;  // pending: a batch claimed and not yet computed (batches_: none left)
    for (int c = 0; c < batches_;) {
      if (ready_[c % kRingBatches].load(std::memory_order_acquire) == c) {
        const int first = c * kBatch, last = std::min(count_, first + kBatch);
        for (int k = first; k < last; ++k) consume(k, k % slots);
        ready_[c % kRingBatches].store(-1, std::memory_order_relaxed);
        consumed_.store(++c, std::memory_order_release);  // after the reads of its slots
        spins = 0;
        continue;
      }
      if (pending < 0) pending = std::min(next_.fetch_add(1, std::memory_order_relaxed), batches_);
      if (pending < batches_ && pending < c + kRingBatches) {  // (the oldest unconsumed batch always is)
        compute_batch(pending);
        pending = -1;
        spins = 0;
      } else {
        if (abort_.load(std::memory_order_acquire)) return;  // the helper threw: fork_join rethrows it
        pause(spins);
      }
    }
  }

  /// A short wait for the other thread; past a few thousand, yield the core (a machine running
  /// more threads than cores may have descheduled the thread this one waits for).
  static void pause(int& spins) {
    if (++spins < 2000) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    } else {
      std::this_thread::yield();
    }
  }

  int batches_ = 0, count_ = 0;
  std::atomic<bool> abort_{false};
  // on cache lines of their own: a thread polling one does not stall the other's writes to the next
  alignas(64) std::atomic<int> next_{0};
  alignas(64) std::atomic<int> consumed_{0};
  alignas(64) std::array<std::atomic<int>, kRingBatches> ready_{};
};

}  // namespace predyn::cloth
