#pragma once
// depthsim's parallel loops and tasks: tbb::parallel_for, tbb::parallel_invoke and
// tbb::task_group, which every library calls through this header (benchmarks excepted).
//
// Why not TBB directly: Debian's libtbb is not built with ThreadSanitizer, so TSan sees
// neither how TBB hands a loop's range to a worker thread nor how the caller waits for the
// workers (both are atomics inside libtbb). It then reports a body's write that the caller
// reads after the loop, or the caller's write that a body reads, as a race. Under TSan the
// wrappers add the edges TBB makes: each call releases a token of its own before the hand-off
// and every body acquires it first; every body releases the call's `done` last and the
// caller acquires it after the join. Nothing is added between two bodies, so a race between
// them is still reported. TBB's own bookkeeping around the bodies (its task objects and
// counters) is left to tests/sanitizers/tsan.supp. Without TSan these are the TBB calls and
// nothing else.
//
// Call them qualified (sim::parallel_for): unqualified, argument-dependent lookup would also
// find TBB's own parallel_for for a tbb::blocked_range.

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_group.h>

#include <concepts>
#include <memory>
#include <utility>

#if defined(__SANITIZE_THREAD__)  // gcc
#define DEPTHSIM_PARALLEL_TSAN 1
#elif defined(__has_feature)  // clang
#if __has_feature(thread_sanitizer)
#define DEPTHSIM_PARALLEL_TSAN 1
#endif
#endif

#ifdef DEPTHSIM_PARALLEL_TSAN
#include <sanitizer/tsan_interface.h>
#endif

namespace depthsim::sim {

namespace parallel_detail {

#ifdef DEPTHSIM_PARALLEL_TSAN
/// Releases `at` when it goes out of scope (also when the body throws).
struct ReleaseOnExit {
    void* at;
    ~ReleaseOnExit() { __tsan_release(at); }
};

/// Acquires `at` when it goes out of scope (also when the join rethrows).
struct AcquireOnExit {
    void* at;
    ~AcquireOnExit() { __tsan_acquire(at); }
};

/// One call's two synchronisation objects, for TSan: `m_start` carries what the caller did
/// before the call to every body, `m_done` what every body did to the caller after the join.
/// Lives on the caller's stack for the whole call.
class HandOff {
  public:
    HandOff() { __tsan_release(&m_start); }
    ~HandOff() { __tsan_acquire(&m_done); }
    HandOff(const HandOff&) = delete;
    HandOff& operator=(const HandOff&) = delete;

    /// `f` between an acquire of the start and a release of the end.
    template <typename F>
    auto wrap(const F& f) {
        return [this, &f](auto&&... args) {
            __tsan_acquire(&m_start);
            const ReleaseOnExit done{&m_done};
            f(std::forward<decltype(args)>(args)...);
        };
    }

  private:
    char m_start = 0;
    char m_done = 0;
};
#endif

}  // namespace parallel_detail

/// tbb::parallel_for(range, body): body(subrange) on disjoint subranges, in parallel.
template <typename Range, typename Body>
requires std::invocable<const Body&, Range&>
void parallel_for(const Range& range, const Body& body) {
#ifdef DEPTHSIM_PARALLEL_TSAN
    parallel_detail::HandOff hand_off;
    tbb::parallel_for(range, hand_off.wrap(body));
#else
    tbb::parallel_for(range, body);
#endif
}

/// tbb::parallel_for(range, body, partitioner), e.g. tbb::simple_partitioner() to split the
/// range down to its grain size.
template <typename Range, typename Body, typename Partitioner>
requires std::invocable<const Body&, Range&>
void parallel_for(const Range& range, const Body& body, Partitioner&& partitioner) {
#ifdef DEPTHSIM_PARALLEL_TSAN
    parallel_detail::HandOff hand_off;
    tbb::parallel_for(range, hand_off.wrap(body), std::forward<Partitioner>(partitioner));
#else
    tbb::parallel_for(range, body, std::forward<Partitioner>(partitioner));
#endif
}

/// tbb::parallel_for(first, last, f): f(i) for every i in [first, last), in parallel.
template <std::integral Index, typename Function>
requires std::invocable<const Function&, Index>
void parallel_for(Index first, Index last, const Function& f) {
#ifdef DEPTHSIM_PARALLEL_TSAN
    parallel_detail::HandOff hand_off;
    tbb::parallel_for(first, last, hand_off.wrap(f));
#else
    tbb::parallel_for(first, last, f);
#endif
}

/// tbb::parallel_invoke(f...): every f(), in parallel; returns when all have returned.
template <typename... Functions>
void parallel_invoke(const Functions&... f) {
#ifdef DEPTHSIM_PARALLEL_TSAN
    parallel_detail::HandOff hand_off;
    tbb::parallel_invoke(hand_off.wrap(f)...);
#else
    tbb::parallel_invoke(f...);
#endif
}

/// tbb::task_group: run(f) hands f to any thread (or runs it at wait()), wait() returns when
/// every task run so far has finished. Under TSan each task sees what the caller did before
/// its own run() (a token per task, so a task is not taken to see what came later), and
/// wait()'s caller sees what every task did.
class TaskGroup {
  public:
    TaskGroup() = default;
    TaskGroup(const TaskGroup&) = delete;
    TaskGroup& operator=(const TaskGroup&) = delete;

    template <typename F>
    void run(F&& f) {
#ifdef DEPTHSIM_PARALLEL_TSAN
        auto token = std::make_unique<char>();
        __tsan_release(token.get());
        m_group.run([this, token = std::move(token), f = std::forward<F>(f)]() {
            __tsan_acquire(token.get());
            const parallel_detail::ReleaseOnExit done{&m_done};
            f();
        });
#else
        m_group.run(std::forward<F>(f));
#endif
    }

    tbb::task_group_status wait() {
#ifdef DEPTHSIM_PARALLEL_TSAN
        const parallel_detail::AcquireOnExit done{&m_done};
#endif
        return m_group.wait();
    }

  private:
    tbb::task_group m_group;
#ifdef DEPTHSIM_PARALLEL_TSAN
    char m_done = 0;
#endif
};

}  // namespace depthsim::sim
