#pragma once
// Correlating a pulsed-ToF transient with every gate at once: for each pixel and
// gate k = [start_k, start_k + width_k), the sums
//
//   G_k = sum over returns r of  rate_r * O_k(l_r / c),
//   O_k(tau) = integral of s(t - tau) over the gate  (pulse_shape.h, seconds)
//
// for all returns and for the direct ones (one surface) alone: the photo-electrons
// one pulse of peak power leaves in gate k (rate_r is the return's photo-electron
// rate at the emitter's power_w, read as the peak power). Ambient light (the
// scene's other emitters) is unpulsed: a gate collects rate x width. Every return
// costs one pair of cumulative evaluations per gate; the path tracing is shared.
// Returns later than a gate are not folded back from earlier pulses (ranges beyond
// c x repetition period / 2 are not modelled).

#include "sensors/tof/foreign_pulses.h"
#include "sensors/tof/pulse_shape.h"
#include "sensors/tof/pulsed_tof_config.h"
#include "sensors/tof/transient.h"

#include <cstddef>
#include <vector>

namespace depthsim::sensors {

class GateCorrelationSink final : public TransientSink {
  public:
    GateCorrelationSink(std::size_t pixels, std::vector<Gate> gates, const PulseShape& pulse);

    void add_return(std::size_t pixel, double electrons_per_s, double length_m,
                    int bounces) override;
    void add_ambient(std::size_t pixel, double electrons_per_s) override;
    /// Other sensors' light (foreign_pulses.h): gated when aligned, else ambient; never in
    /// signal().
    void add_light_return(std::size_t pixel, std::size_t light, double electrons_per_s,
                          double length_m, int bounces) override;
    void set_foreign(ForeignPulseParts parts) { m_foreign = std::move(parts); }

    std::size_t gate_count() const { return m_gates.size(); }
    /// G_k of every return: e- per pulse.
    double gated(std::size_t pixel, std::size_t gate) const {
        return m_all[pixel * m_gates.size() + gate];
    }
    /// Sum of the return rates (e-/s at peak power), all and direct; ambient (e-/s).
    double signal(std::size_t pixel) const { return m_signal[pixel]; }
    double signal_direct(std::size_t pixel) const { return m_signal_direct[pixel]; }
    double ambient(std::size_t pixel) const { return m_ambient[pixel]; }

  private:
    // Adds a return of `rate` delayed by `delay` s to the gates.
    void gate(std::size_t pixel, double rate, double delay);

    std::vector<Gate> m_gates;
    ForeignPulseParts m_foreign;
    PulseShape m_pulse;
    std::vector<double> m_all;  // pixels x gates
    std::vector<double> m_signal, m_signal_direct, m_ambient;
};

}  // namespace depthsim::sensors
