#pragma once
// The direct-ToF transient as a SPAD sees it: for each pixel and TDC bin
// b = [b dt, (b + 1) dt) after the laser trigger, the mean number of detected
// photons of the sensor's own light per laser cycle,
//
//   lambda_b = sum over returns r of  rate_r * integral over bin b of (s * j)(t - l_r / c)
//
// with s the unit-peak pulse shape (pulse_shape.h), j the Gaussian timing jitter
// (SPAD, TDC and laser together) and rate_r the return's detection rate at the
// emitter's peak power (the photon detection efficiency stands in for the quantum
// efficiency). Ambient light is recorded as a rate (detections per second) and
// added flat by the counting model (spad_counting.h). Returns beyond the last bin
// are dropped (no wrap-around from earlier cycles).

#include "sensors/tof/foreign_pulses.h"
#include "sensors/tof/pulse_shape.h"
#include "sensors/tof/transient.h"

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace depthsim::sensors {

/// F_j(x) = integral over (-inf, x] of the jittered pulse s * j (seconds): exact for
/// no jitter and for a Gaussian pulse, tabulated (4096 steps over its support,
/// Simpson quadrature, 1024 steps over +-6.1 sigma of the jitter) otherwise.
class ArrivalProfile {
  public:
    ArrivalProfile(const PulseShape& pulse, double jitter_rms_s);
    double cumulative(double x_s) const;
    /// An interval outside which the jittered pulse is negligible (< 1e-8 of its peak).
    double begin_s() const { return m_begin; }
    double end_s() const { return m_end; }

  private:
    PulseShape m_pulse;
    std::optional<PulseShape> m_combined;  // Gaussian pulse (x) Gaussian jitter
    double m_jitter;
    double m_begin, m_end, m_step;
    std::vector<double> m_table;  // empty: analytic
};

class SpadHistogramSink final : public TransientSink {
  public:
    SpadHistogramSink(std::size_t pixels, int bins, double bin_width_s,
                      const ArrivalProfile& profile);

    void add_return(std::size_t pixel, double detections_per_s, double length_m,
                    int bounces) override;
    void add_ambient(std::size_t pixel, double detections_per_s) override;
    /// Other sensors' light (foreign_pulses.h): binned when aligned, else ambient; never in
    /// signal().
    void add_light_return(std::size_t pixel, std::size_t light, double detections_per_s,
                          double length_m, int bounces) override;
    void set_foreign(ForeignPulseParts parts) { m_foreign = std::move(parts); }

    int bin_count() const { return m_bins; }
    /// lambda_b of the own light (detections per cycle), bins of one pixel.
    std::span<const double> returns(std::size_t pixel) const {
        return {m_lambda.data() + pixel * static_cast<std::size_t>(m_bins),
                static_cast<std::size_t>(m_bins)};
    }
    /// Sum of the return rates, all and direct (detections/s at peak power), ambient (1/s).
    double signal(std::size_t pixel) const { return m_signal[pixel]; }
    double signal_direct(std::size_t pixel) const { return m_signal_direct[pixel]; }
    double ambient(std::size_t pixel) const { return m_ambient[pixel]; }

  private:
    // Adds a return of `rate` delayed by `delay` s to the bins.
    void bin(std::size_t pixel, double rate, double delay);

    ForeignPulseParts m_foreign;
    int m_bins;
    double m_bin_width;
    const ArrivalProfile& m_profile;
    std::vector<double> m_lambda;  // pixels x bins
    std::vector<double> m_signal, m_signal_direct, m_ambient;
};

}  // namespace depthsim::sensors
