#include "sim/trace_clock.h"

namespace depthsim::sim {

TraceClock::TraceClock() : m_start_time(std::chrono::steady_clock::now()), m_start_ticks(ticks()) {}

void TraceClock::add(std::uint64_t ticks) {
    // Each thread takes the next slot the first time it adds, to any clock; the numbering is
    // only a spread over cache lines, so it may be shared by every clock in the process.
    static std::atomic<std::size_t> next_slot{0};
    thread_local const std::size_t slot =
        next_slot.fetch_add(1, std::memory_order_relaxed) % kSlots;
    m_slots[slot].ticks.fetch_add(ticks, std::memory_order_relaxed);
}

std::uint64_t TraceClock::total_ticks() const {
    std::uint64_t sum = 0;
    for (const Slot& s : m_slots) sum += s.ticks.load(std::memory_order_relaxed);
    return sum;
}

double TraceClock::seconds(std::uint64_t from, std::uint64_t to) const {
    if (to <= from) return 0.0;
    const std::uint64_t elapsed_ticks = ticks() - m_start_ticks;
    const double elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start_time).count();
    if (elapsed_ticks == 0 || !(elapsed_s > 0.0)) return 0.0;
    return static_cast<double>(to - from) * (elapsed_s / static_cast<double>(elapsed_ticks));
}

}  // namespace depthsim::sim
