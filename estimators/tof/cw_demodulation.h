#pragma once
// N-tap demodulation of one continuous-wave ToF modulation frequency.
//
// Model (the CW-ToF sensor's, docs/sensors/tof_cw.md): a return whose optical path
// (emitter -> surface -> pixel) is l has phase phi = 2 pi f l / c, and correlation
// sample k, taken at reference phase theta_k, collects
//
//     q_k = B + A corr(phi - theta_k)        (electrons)
//
// with corr = cos for a sinusoidal waveform. Writing A cos(phi - theta_k) =
// a cos(theta_k) + b sin(theta_k) with a = A cos(phi), b = A sin(phi), the samples are
// linear in (B, a, b); the least-squares solution over the N samples gives
//
//     phi = atan2(b, a) in [0, 2 pi),  A = sqrt(a^2 + b^2),  B = the fitted offset.
//
// For evenly spaced phases theta_k = 2 pi k / N this is bin 1 of the N-point DFT
// (a = 2/N sum q_k cos theta_k, b = 2/N sum q_k sin theta_k, B = mean q_k); for any other
// set of at least three distinct phases it is the full three-parameter fit, which is
// unbiased where "subtract the mean, then fit a and b" is not (the mean of uneven
// samples still contains part of the cosine).
//
// Failure modes: a waveform with harmonics (square, trapezoid) aliases the harmonics
// m = +-1 mod N into bin 1, a phase error periodic in phi ("wiggling", not corrected
// here; see cw_demodulation.cpp for the square-wave formula); several returns in one
// pixel (multipath, mixed pixels at edges) give the phase of their phasor sum.

#include <span>
#include <vector>

namespace depthsim::estimators::tof {

/// One frequency's demodulated signal, in electrons and radians.
struct Phasor {
    double offset_e = 0.0;     ///< B: the fitted offset (ambient + mean signal), e-
    double a_e = 0.0;          ///< A cos(phi), e-
    double b_e = 0.0;          ///< A sin(phi), e-
    double amplitude_e = 0.0;  ///< A = |a + i b|, e-
    double phase_rad = 0.0;    ///< phi = atan2(b, a) mapped into [0, 2 pi)
};

/// The least-squares demodulator for one fixed set of N >= 3 tap phases; immutable.
class CwDemodulator {
  public:
    /// Builds the fit for `tap_phase_rad` (radians); throws sim::InternalError unless
    /// there are at least three phases distinct modulo 2 pi (checked by the frame reader).
    explicit CwDemodulator(std::span<const double> tap_phase_rad);

    /// Number of correlation samples N.
    std::size_t tap_count() const { return m_phases.size(); }
    /// Whether the phases are 2 pi k / N in some order (the fit is then the DFT).
    bool evenly_spaced() const { return m_evenly_spaced; }

    /// Demodulates N samples `electrons` (e-, tap order as the phases); thread-safe.
    Phasor demodulate(std::span<const double> electrons) const;

    /// First-order standard deviation (rad) of the demodulated phase of `p`, each sample
    /// having shot noise of variance equal to its fitted expected charge
    /// max(B + a cos theta_k + b sin theta_k, 0) plus `extra_variance_e2` (e-^2: read noise,
    /// quantisation). +inf when the amplitude is 0. For N evenly spaced phases and N != 3
    /// it is sqrt(2 (B + extra) / N) / A (derivation in cw_demodulation.cpp).
    double phase_sigma_rad(const Phasor& p, double extra_variance_e2) const;

  private:
    std::vector<double> m_phases;
    // Rows of the least-squares solution (M^T M)^-1 M^T for (B, a, b), M_k = [1 cos sin].
    std::vector<double> m_solve_offset;
    std::vector<double> m_solve_a;
    std::vector<double> m_solve_b;
    bool m_evenly_spaced = false;
};

/// Number of phases among `tap_phase_rad` that are distinct modulo 2 pi (to 1e-9 rad).
std::size_t distinct_phase_count(std::span<const double> tap_phase_rad);

}  // namespace depthsim::estimators::tof
