#include "tools/pipeline/frame_pacer.h"

#include "sim/error.h"
#include "sim/interrupt.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

namespace depthsim::pipeline {

double SteadyPacerClock::now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

void SteadyPacerClock::sleep_until(double t_s) {
    constexpr double kStep_s = 0.05;  // how soon a signal ends the wait
    for (double now = now_s(); now < t_s; now = now_s()) {
        sim::check_interrupt();
        std::this_thread::sleep_for(std::chrono::duration<double>(std::min(t_s - now, kStep_s)));
    }
}

double PacedFrame::fps() const {
    if (index == 0) return 0.0;
    return interval_s > 0.0 ? 1.0 / interval_s : std::numeric_limits<double>::infinity();
}

double PaceSummary::fps() const {
    return frames > 1 && elapsed_s > 0.0 ? static_cast<double>(frames - 1) / elapsed_s : 0.0;
}

FramePacer::FramePacer(double rate_hz, PacerClock& clock) : m_clock(clock) {
    DS_CHECK(rate_hz > 0.0 && std::isfinite(rate_hz), "rate_hz {}", rate_hz);
    m_summary.rate_hz = rate_hz;
}

PacedFrame FramePacer::release() {
    PacedFrame f;
    f.index = m_summary.frames;
    const double ready = m_clock.now_s();
    if (f.index == 0) m_t0_s = ready;
    // From the index, not by adding periods, so rounding does not drift over long runs.
    f.due_s = static_cast<double>(f.index) / m_summary.rate_hz;
    f.ready_s = ready - m_t0_s;
    if (f.ready_s < f.due_s) {
        m_clock.sleep_until(m_t0_s + f.due_s);
    } else {
        f.late_s = f.ready_s - f.due_s;
    }
    f.released_s = m_clock.now_s() - m_t0_s;
    f.interval_s = f.index == 0 ? 0.0 : f.released_s - m_last_release_s;
    m_last_release_s = f.released_s;

    ++m_summary.frames;
    if (f.late()) ++m_summary.late;
    m_summary.worst_late_s = std::max(m_summary.worst_late_s, f.late_s);
    m_summary.elapsed_s = f.released_s;
    return f;
}

}  // namespace depthsim::pipeline
