#include "sensors/capture_timing.h"

#include "sim/trace_clock.h"

namespace depthsim::sensors {

PhaseTimer::PhaseTimer(CaptureTiming* timing, CapturePhase phase)
    : m_timing(timing), m_phase(phase) {
    if (!m_timing) return;
    if (m_timing->trace) m_trace_start = m_timing->trace->total_ticks();
    m_start = std::chrono::steady_clock::now();
}

PhaseTimer::~PhaseTimer() {
    if (!m_timing) return;
    PhaseTime& t = (*m_timing)[m_phase];
    t.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
    if (m_timing->trace) {
        t.trace_thread_s += m_timing->trace->seconds(m_trace_start, m_timing->trace->total_ticks());
    }
}

}  // namespace depthsim::sensors
