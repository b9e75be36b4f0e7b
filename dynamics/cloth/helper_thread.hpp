#pragma once
/// A second thread for the garment's evaluations: a two-way fork–join without allocation per call,
/// a loop over indices shared in chunks, and an ordered pipeline in which both threads compute
/// element kernels while the caller adds them up in element order — so a run gives the same numbers
/// to the bit with one thread or two.
///
/// No work waits for the helper to be scheduled. Work is claimed with atomic operations, and the
/// caller claims whatever the helper has not started: the helper's part of a fork–join, the chunks
/// of a loop, the batches of a pipeline. A thread claims only work it starts at once, so a helper
/// that the OS deschedules (another process busy on every core) delays the caller only if it is
/// inside its part — in the middle of a chunk or batch, where it spends that time — and the caller
/// does everything else at one-thread speed. A helper found late then rests for a while
/// (HelperThread::rest): on a busy machine the caller runs alone, as with one thread.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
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
  using Clock = std::chrono::steady_clock;
  /// A post the helper has not woken for after this long, or a wait this long for work it has
  /// claimed, means the OS is not running it: its cores are busy with other processes.
  static constexpr Clock::duration kLate = std::chrono::milliseconds(1);

  /// rest_when_late: whether the helper sits out calls after it has been late (see rest()); without
  /// it every call is offered to the helper, for tests that need it to take part.
  explicit HelperThread(bool rest_when_late = true) : rests_(rest_when_late), thread_([this] { loop(); }) {}
  ~HelperThread() {
    stop_.store(true, std::memory_order_release);
    posted_.fetch_add(1, std::memory_order_acq_rel);
    posted_.notify_one();
    thread_.join();
  }
  HelperThread(const HelperThread&) = delete;
  HelperThread& operator=(const HelperThread&) = delete;

  /// Runs task(0) and task(1), each once, and returns when both have returned. task(0) runs on the
  /// caller; task(1) on the helper if the helper has claimed it by the time task(0) returns, else
  /// on the caller after task(0) — so a descheduled helper delays nothing. While the helper rests
  /// (see rest()), both parts run on the caller without waking it. An exception from either part
  /// is rethrown here, after both parts have ended (part 1's, if both threw). One caller at a
  /// time, and not from inside a task (not reentrant).
  template <class Task>
  void fork_join(Task& task) {
    const Clock::time_point now = Clock::now();
    const bool posted = use_helper(now);
    unsigned generation = 0;
    if (posted) {
      fn_ = [](void* c, int part) { (*static_cast<Task*>(c))(part); };
      ctx_ = &task;
      generation = posted_.load(std::memory_order_relaxed) + 1;  // only the caller posts
      // the helper has woken for every earlier post: this one is the oldest it has not seen
      if (observed_.load(std::memory_order_relaxed) == generation - 1) unobserved_since_ = now;
      posted_.store(generation, std::memory_order_release);
      posted_.notify_one();
    }
    std::exception_ptr caller_error, part1_error;
    try {
      task(0);
    } catch (...) {
      caller_error = std::current_exception();
    }
    if (!posted || claim(generation)) {  // the helper has not started part 1: run it here
      try {
        task(1);
      } catch (...) {
        part1_error = std::current_exception();
      }
    } else {  // the helper runs part 1: wait for its end
      if (finished_.load(std::memory_order_acquire) != generation) {
        const Clock::time_point wait_start = Clock::now();
        for (unsigned seen = finished_.load(std::memory_order_acquire); seen != generation;
             seen = finished_.load(std::memory_order_acquire))
          wait_while_equal(finished_, seen);
        if (Clock::now() - wait_start >= kLate) stalled_ = true;
      }
      part1_error = std::exchange(helper_error_, nullptr);
      if (++prompt_calls_ == kPromptCallsToShortenRest) {
        rest_ = std::max(rest_ / 2, kMinRest);
        prompt_calls_ = 0;
      }
    }
    if (stalled_) rest(Clock::now());
    if (part1_error) std::rethrow_exception(part1_error);
    if (caller_error) std::rethrow_exception(caller_error);
  }

  /// For a caller inside a task that has waited kLate for work the helper claimed (the helper is
  /// descheduled in the middle of it): the helper rests from the end of this fork_join on.
  void note_stall() { stalled_ = true; }

 private:
  /// Whether to post this call to the helper: not while it rests, nor if it has left a post
  /// unobserved for kLate (it then starts a rest).
  bool use_helper(Clock::time_point now) {
    if (!rests_) return true;
    if (now < rest_until_) return false;
    if (observed_.load(std::memory_order_relaxed) != posted_.load(std::memory_order_relaxed) &&
        now - unobserved_since_ >= kLate) {
      rest(now);
      return false;
    }
    return true;
  }

  /// The helper sits out the calls of the next `rest_` (the caller runs them alone, at one-thread
  /// speed). A helper that sleeps for long stops counting as load on its core, so the OS gives the
  /// caller the share of a one-thread run; waking it only to find it late again would cost the
  /// caller instead. Each rest doubles the next, up to kMaxRest; calls the helper takes part in
  /// halve it again, so that on an idle machine a rare late wake costs a millisecond.
  void rest(Clock::time_point now) {
    stalled_ = false;
    if (!rests_) return;
    rest_until_ = now + rest_;
    rest_ = std::min(2 * rest_, kMaxRest);
    prompt_calls_ = 0;
  }

  /// Part 1 of `generation` for the calling thread, if the other has not taken it. `claimed_` is
  /// `posted_ − 1` until one thread takes part 1 of the posted call, then `posted_`.
  bool claim(unsigned generation) {
    unsigned unclaimed = generation - 1;
    return claimed_.compare_exchange_strong(unclaimed, generation, std::memory_order_acq_rel);
  }

  void loop() {
    unsigned seen = 0;
    for (;;) {
      wait_while_equal(posted_, seen);
      seen = posted_.load(std::memory_order_acquire);
      if (stop_.load(std::memory_order_acquire)) return;
      observed_.store(seen, std::memory_order_relaxed);
      // a failed claim: the caller ran part 1 (and may have posted again: `seen` is then stale and
      // its claim fails too; the next wait returns at once)
      if (!claim(seen)) continue;
      try {
        fn_(ctx_, 1);  // fn_ and ctx_ are this call's: the caller waits for `finished_` before the next
      } catch (...) {
        helper_error_ = std::current_exception();
      }
      finished_.store(seen, std::memory_order_release);
      finished_.notify_one();
    }
  }

  static constexpr Clock::duration kMinRest = std::chrono::milliseconds(1), kMaxRest = std::chrono::seconds(1);
  static constexpr int kPromptCallsToShortenRest = 64;

  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  std::exception_ptr helper_error_;  // written by the helper before `finished_`, read after it
  // the caller's: when the helper rests until, the next rest's length, the calls it has taken
  // part in since the last change of `rest_`, when the oldest post it has not woken for was made
  Clock::time_point rest_until_{}, unobserved_since_{};
  Clock::duration rest_ = kMinRest;
  int prompt_calls_ = 0;
  bool stalled_ = false;
  const bool rests_;
  std::atomic<unsigned> posted_{0}, claimed_{0}, finished_{0};
  std::atomic<unsigned> observed_{0};  // the last post the helper has woken for
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: starts after the flags exist
};

/// A range of chunk numbers [first, last) taken one at a time from either end: from the front by
/// the thread it belongs to, from the back by the other thread once that one has run out of its
/// own. Each chunk is taken once; the owner's claims touch a cache line only it uses until the
/// other thread comes to help.
class ChunkRange {
 public:
  void reset(int first, int last) { bounds_.store(pack(first, last), std::memory_order_relaxed); }
  /// The first chunk left, or −1 if none is.
  int take_front() { return take(true); }
  /// The last chunk left, or −1 if none is.
  int take_back() { return take(false); }

 private:
  static std::uint64_t pack(int first, int last) {
    return static_cast<std::uint32_t>(first) | std::uint64_t{static_cast<std::uint32_t>(last)} << 32;
  }
  int take(bool front) {
    std::uint64_t v = bounds_.load(std::memory_order_relaxed);
    for (;;) {
      const int first = static_cast<int>(v & 0xffffffffu), last = static_cast<int>(v >> 32);
      if (first >= last) return -1;
      const std::uint64_t rest = front ? pack(first + 1, last) : pack(first, last - 1);
      if (bounds_.compare_exchange_weak(v, rest, std::memory_order_relaxed)) return front ? first : last - 1;
    }
  }
  alignas(64) std::atomic<std::uint64_t> bounds_{0};
};

/// Calls per_index(i) once for each i in [0, count), on the caller and, if there is one, the
/// helper, in chunks (about 32 per thread): each thread runs the chunks of its half from the front,
/// then those the other has not started from the back. For loops whose iterations write disjoint
/// data; which thread runs an index changes nothing in the results.
template <class PerIndex>
void for_each_index(HelperThread* helper, int count, PerIndex&& per_index) {
  if (!helper) {
    for (int i = 0; i < count; ++i) per_index(i);
    return;
  }
  if (count <= 0) return;
  constexpr int kChunks = 64;
  const int chunk = (count + kChunks - 1) / kChunks, chunks = (count + chunk - 1) / chunk;
  ChunkRange halves[2];
  halves[0].reset(0, chunks / 2);
  halves[1].reset(chunks / 2, chunks);
  auto run_chunk = [&](int c) {
    for (int i = c * chunk, end = std::min(count, i + chunk); i < end; ++i) per_index(i);
  };
  auto part = [&](int p) {
    for (int c = halves[p].take_front(); c >= 0; c = halves[p].take_front()) run_chunk(c);
    for (int c = halves[1 - p].take_back(); c >= 0; c = halves[1 - p].take_back()) run_chunk(c);
  };
  helper->fork_join(part);  // publishes the ranges to the helper
}

/// for_each_index under the name the simulator calls.
template <class PerIndex>
void for_each_in_halves(HelperThread* helper, int count, PerIndex&& per_index) {
  for_each_index(helper, count, std::forward<PerIndex>(per_index));
}

/// Runs `count` element kernels on the caller and, if there is one, the helper, and hands their
/// results to `consume` on the caller in element order (k = 0, 1, …).
///   compute(k, slot): element k's kernel, writing its results into ring slot `slot` only;
///   consume(k, slot): adds slot's results into the shared sums (gradient, Hessian values, energy).
/// Batches of `kBatch` elements are claimed from a shared counter and computed into a ring of
/// `kRingBatches` batches; a batch's slots are reused once the caller has consumed it. A batch is
/// claimed only when its ring place is free, and computed at once, so the caller waits only for a
/// batch the helper is in the middle of; one the helper has not claimed, the caller computes. The
/// ring (`kBatch × kRingBatches` slots) belongs to the caller, sized to stay in the cache.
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
        else caller_part(compute_batch, consume, *helper);
      } catch (...) {  // the other thread stops waiting for batches that will never come
        abort_.store(true, std::memory_order_release);
        throw;
      }
    };
    helper->fork_join(task);  // publishes the resets above to the helper
  }

 private:
  static constexpr int kNoneLeft = -1, kRingFull = -2;
  static constexpr int kSpins = 2000;  // about 60 µs

  /// The next batch, claimed for the calling thread if there is one and its ring place is free;
  /// else kNoneLeft (every batch is claimed) or kRingFull (wait for the caller to consume).
  int claim() {
    int b = next_.load(std::memory_order_relaxed);
    for (;;) {
      if (b >= batches_) return kNoneLeft;
      // acquire: the slots' last reads by consume happen before this thread's kernels write them
      if (b >= consumed_.load(std::memory_order_acquire) + kRingBatches) return kRingFull;
      if (next_.compare_exchange_weak(b, b + 1, std::memory_order_relaxed)) return b;
    }
  }

  /// The helper: claim and compute batches until every batch is taken. A full ring means the
  /// caller is behind with its sums; the helper waits for it with a short spin only and otherwise
  /// leaves the rest to the caller, so that it never gives up its core while the caller may be
  /// waiting for part 1 to return.
  template <class ComputeBatch>
  void helper_part(ComputeBatch& compute_batch) {
    for (int spins = 0;;) {
      if (abort_.load(std::memory_order_acquire)) return;
      const int b = claim();
      if (b == kNoneLeft) return;
      if (b == kRingFull) {
        if (++spins > kSpins) return;
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
        continue;
      }
      compute_batch(b);
      spins = 0;
    }
  }

  /// The caller: consume the batches in order; while the next is not ready, compute a free one.
  /// Waiting for a batch the helper is in the middle of: a short spin, then yield the core (a
  /// machine running more threads than cores may have descheduled the helper); a wait of
  /// HelperThread::kLate is reported, and the helper rests from the next call on.
  template <class ComputeBatch, class Consume>
  void caller_part(ComputeBatch& compute_batch, Consume& consume, HelperThread& helper) {
    HelperThread::Clock::time_point yield_start;
    for (int c = 0, spins = 0; c < batches_;) {
      if (ready_[c % kRingBatches].load(std::memory_order_acquire) == c) {
        const int first = c * kBatch, last = std::min(count_, first + kBatch);
        for (int k = first; k < last; ++k) consume(k, k % slots);
        consumed_.store(++c, std::memory_order_release);  // after the reads of its slots
        spins = 0;
        continue;
      }
      const int b = claim();
      if (b >= 0) {
        compute_batch(b);
        spins = 0;
        continue;
      }
      // batch c is the helper's, in the middle of its kernels
      if (abort_.load(std::memory_order_acquire)) return;  // the helper threw: fork_join rethrows it
      if (++spins < kSpins) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
        continue;
      }
      if (spins == kSpins) yield_start = HelperThread::Clock::now();
      else if (HelperThread::Clock::now() - yield_start >= HelperThread::kLate) helper.note_stall();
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
