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
    gate(pixel, rate, length_m / kSpeedOfLight);
    m_signal[pixel] += rate;
    if (bounces == 1) m_signal_direct[pixel] += rate;
}

void GateCorrelationSink::gate(std::size_t pixel, double rate, double delay) {
    const std::size_t n = m_gates.size();
    for (std::size_t k = 0; k < n; ++k) {
        const double e = rate * m_pulse.overlap(delay, m_gates[k].start_s, m_gates[k].end_s());
        m_all[pixel * n + k] += e;
    }
}

void GateCorrelationSink::add_light_return(std::size_t pixel, std::size_t light, double rate,
                                           double length_m, int bounces) {
    if (light == 0) {
        add_return(pixel, rate, length_m, bounces);
        return;
    }
    route_foreign_return(
        m_foreign, light, rate, length_m, kSpeedOfLight,
        [&](double r, double delay) { gate(pixel, r, delay); },
        [&](double r) { m_ambient[pixel] += r; });
}

void GateCorrelationSink::add_ambient(std::size_t pixel, double rate) { m_ambient[pixel] += rate; }

}  // namespace depthsim::sensors
