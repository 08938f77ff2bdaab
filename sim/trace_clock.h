#pragma once
// Time spent inside the ray tracer's queries, summed over the threads that made them, for
// `depthsim render --stats` (docs/cli/render.md#stats). A RayTracer feeds a TraceClock only
// while one is attached (RayTracer::set_trace_clock); otherwise a query costs one null test.
//
// Each query is timed by a Scope: two reads of the CPU's time-stamp counter and one relaxed
// add to a counter on the thread's own cache line. On the development machine (AMD EPYC, 2
// cores, shared) that adds about 15 ns to a query of about 80 ns (one ray, default scene);
// one counter read, about 10 ns, falls inside the timed interval and is counted as tracing.
// Ticks are turned into seconds at the counter's rate measured against steady_clock since
// the clock was made. Without an x86 time-stamp counter the ticks are steady_clock
// nanoseconds. Timing never changes a result.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>

#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#endif

namespace depthsim::sim {

class TraceClock {
  public:
    /// The clock's own ticks: the time-stamp counter, or steady_clock nanoseconds.
    static std::uint64_t ticks() {
#if defined(__x86_64__) || defined(__i386__)
        return __rdtsc();
#else
        return static_cast<std::uint64_t>(
            std::chrono::steady_clock::now().time_since_epoch().count());
#endif
    }

    /// Times one query while it lives, into `clock` (nothing when it is null).
    class Scope {
      public:
        explicit Scope(TraceClock* clock) : m_clock(clock) {
            if (m_clock) m_start = ticks();
        }
        ~Scope() {
            if (!m_clock) return;
            // A counter that went back (a thread moved to a core whose counter lags) adds 0.
            const std::uint64_t end = ticks();
            if (end > m_start) m_clock->add(end - m_start);
        }
        Scope(const Scope&) = delete;
        Scope& operator=(const Scope&) = delete;

      private:
        TraceClock* m_clock;
        std::uint64_t m_start = 0;
    };

    TraceClock();
    TraceClock(const TraceClock&) = delete;
    TraceClock& operator=(const TraceClock&) = delete;

    /// Ticks inside timed queries so far, summed over every thread. A query in flight is
    /// counted once it ends; read between parallel loops for an exact value.
    std::uint64_t total_ticks() const;
    /// The seconds between two total_ticks() readings `from` <= `to` (at the tick rate
    /// measured up to now).
    double seconds(std::uint64_t from, std::uint64_t to) const;
    /// Adds `ticks` to the calling thread's counter.
    void add(std::uint64_t ticks);

  private:
    // One counter per cache line; each thread adds to its own (threads past kSlots share
    // one, still adding correctly, only slower).
    static constexpr std::size_t kSlots = 64;
    struct alignas(64) Slot {
        std::atomic<std::uint64_t> ticks{0};
    };
    std::array<Slot, kSlots> m_slots;
    std::chrono::steady_clock::time_point m_start_time;
    std::uint64_t m_start_ticks;
};

}  // namespace depthsim::sim
