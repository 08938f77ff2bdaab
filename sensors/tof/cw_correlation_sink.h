#pragma once
// Correlating a CW-ToF transient with every tap at once: for each pixel and each
// correlation sample t (a frequency f_t and a tap phase theta_t), the sums
//
//   S_t = sum over returns r of  rate_r * C(2 pi f_t l_r / c + dphi_pixel - theta_t)
//   D   = sum over returns of rate_r,   A = ambient rate
//
// for all returns and for the direct ones (one surface) alone, from which the
// expected tap electrons follow for any exposure:
//   q_t = exposure * [ (D + contrast * S_t) / 2 + A / 2 ].
// Every return costs one correlation evaluation per sample; the path tracing is
// shared by all of them.

#include "sensors/tof/correlation.h"
#include "sensors/tof/transient.h"
#include "sim/math.h"

#include <complex>
#include <cstddef>
#include <span>
#include <vector>

namespace depthsim::sensors {

/// One correlation sample: a modulation frequency and a tap phase.
struct CorrelationTarget {
    double frequency_hz = 0.0;
    double phase_rad = 0.0;
};

using sim::kSpeedOfLight;

class CwCorrelationSink final : public TransientSink {
  public:
    /// `pixel_phase_offset_rad` (per pixel, may be empty) shifts every return's phase
    /// by the same angle at every frequency (a pixel's phase offset). `bins` x `bin_width_m` (0
    /// bins: none) also bins the returns' rates by optical path length, for the transient export.
    /// `track_direct` false skips the direct-only sums (correlated_direct() and
    /// signal_direct() are then 0): they serve the multipath ground truth only.
    CwCorrelationSink(std::size_t pixels, std::vector<CorrelationTarget> targets,
                      const Correlation& correlation, std::vector<float> pixel_phase_offset_rad,
                      int bins = 0, double bin_width_m = 0.0, bool track_direct = true);

    /// Clears the pixel's sums: the sink is kept from frame to frame.
    void begin_pixel(std::size_t pixel) override;
    void add_return(std::size_t pixel, double electrons_per_s, double length_m,
                    int bounces) override;
    void add_ambient(std::size_t pixel, double electrons_per_s) override;

    std::size_t target_count() const { return m_targets.size(); }
    /// S_t of all returns, D, the direct-only S_t and D, and A (electrons per second).
    double correlated(std::size_t pixel, std::size_t target) const {
        return correlation_of(m_all.data() + pixel * m_stride, target);
    }
    double correlated_direct(std::size_t pixel, std::size_t target) const {
        return m_track_direct ? correlation_of(m_direct.data() + pixel * m_stride, target) : 0.0;
    }
    double signal(std::size_t pixel) const { return m_signal[pixel]; }
    double signal_direct(std::size_t pixel) const {
        return m_track_direct ? m_signal_direct[pixel] : 0.0;
    }
    double ambient(std::size_t pixel) const { return m_ambient[pixel]; }
    /// The binned transient (electrons per second per bin), or empty.
    const std::vector<float>& bins() const { return m_bins; }
    int bin_count() const { return m_bin_count; }

  private:
    // With the sine correlation, S_t = Re Z_f cos theta_t + Im Z_f sin theta_t for the phasor
    // Z_f = sum rate_r e^{i phi_r} of the target's frequency group: two sums per frequency
    // instead of one per target. Any other correlation keeps one sum per target.
    double correlation_of(const double* sums, std::size_t target) const {
        if (!m_phasors) return sums[target];
        const std::size_t g = 2 * m_group[target];
        return sums[g] * m_cos_theta[target] + sums[g + 1] * m_sin_theta[target];
    }

    std::vector<CorrelationTarget> m_targets;
    Correlation m_correlation;
    std::vector<float> m_phase_offset;
    bool m_track_direct;
    bool m_phasors;                                // the sine correlation: phasor sums
    std::vector<std::size_t> m_group;              // per target: its run of equal frequencies
    std::vector<double> m_group_frequency_hz;      // per group
    std::vector<double> m_cos_theta, m_sin_theta;  // per target
    std::size_t m_stride;                          // sums per pixel
    std::vector<double> m_all;                     // pixels x stride
    std::vector<double> m_direct;                  // pixels x stride
    std::vector<double> m_signal, m_signal_direct, m_ambient;
    int m_bin_count;
    double m_bin_width_m;
    std::vector<float> m_bins;  // pixels x bins
};

/// Least-squares phase (rad, [0, 2 pi)) of samples q_t = B + A cos(phi - theta_t)
/// at known phases (N >= 3): the first-harmonic fit, DFT bin 1 for evenly spaced
/// phases. Also returns the amplitude A if `amplitude` is given.
double demodulate_phase(const double* samples, const double* phases_rad, std::size_t n,
                        double* amplitude = nullptr);

/// demodulate_phase() for one set of tap phases, its least-squares system solved once: each
/// fit is then two dot products and an arc tangent (for every pixel of a frame).
class PhaseFit {
  public:
    /// At least 3 phases (rad) that determine the fit.
    explicit PhaseFit(std::span<const double> phases_rad);
    /// The phase (rad, [0, 2 pi)) of one sample per tap phase; the amplitude if asked.
    double phase(const double* samples, double* amplitude = nullptr) const;
    /// The fit's first harmonic a + i b = A e^{i phi} of one sample per tap phase.
    std::complex<double> phasor(const double* samples) const;

  private:
    std::vector<double> m_cos_row, m_sin_row;  // a = sum m_cos_row[t] q_t, b likewise
};

}  // namespace depthsim::sensors
