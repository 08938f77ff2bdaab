#include "sensors/tof/gate_correlation_sink.h"

#include "sensors/tof/cw_correlation_sink.h"

#include <cmath>

namespace depthsim::sensors {

GateCorrelationSink::GateCorrelationSink(std::size_t pixels, std::vector<Gate> gates,
                                         const PulseShape& pulse)
    : m_gates(std::move(gates)),
      m_pulse(pulse),
      m_all(pixels * m_gates.size(), 0.0),
      m_signal(pixels, 0.0),
      m_signal_direct(pixels, 0.0),
      m_ambient(pixels, 0.0) {}

void GateCorrelationSink::add_return(std::size_t pixel, double rate, double length_m, int bounces) {
    if (!std::isfinite(length_m)) {  // a directional source has no delay: unpulsed
        add_ambient(pixel, rate);
        return;
    }
    const double delay = length_m / kSpeedOfLight;
    const std::size_t n = m_gates.size();
    const bool direct = bounces == 1;
    for (std::size_t k = 0; k < n; ++k) {
        const double e = rate * m_pulse.overlap(delay, m_gates[k].start_s, m_gates[k].end_s());
        m_all[pixel * n + k] += e;
    }
    m_signal[pixel] += rate;
    if (direct) m_signal_direct[pixel] += rate;
}

void GateCorrelationSink::add_ambient(std::size_t pixel, double rate) { m_ambient[pixel] += rate; }

}  // namespace depthsim::sensors
