#pragma once
// The continuous-wave ToF range estimator: raw taps of a tof_cw frame in, range,
// amplitude, confidence and validity out (channels listed in cw_tof_estimator.cpp and
// docs/cli/estimate.md, "tof-cw").
//
// Per pixel: DN -> electrons q = (DN - black_level) / K; per frequency the least-squares
// demodulation (cw_demodulation.h) gives phase phi_i, amplitude A_i and offset B_i, and the
// wrapped half path r_i = c phi_i / (4 pi f_i) in [0, c / (2 f_i)); the frequencies are
// unwrapped together (phase_unwrapping.h) into the half optical path h; h is the range
// when the emitter is at the camera centre, and otherwise the range d along the pixel's
// ray u solves d + |d u - e| = 2 h:  d = (l^2 - |e|^2) / (2 (l - u.e)), l = 2 h.
//
// Noise: each sample has shot-noise variance equal to its fitted expected charge plus read
// noise (sidecar /sensor/pixel/read_noise_e, 0 if absent) and DN quantisation 1 / (12 K^2),
// which gives sigma_phi_i (cw_demodulation.h; sqrt(2 (B_i + s^2) / N) / A_i for evenly
// spaced taps), sigma_r_i = c sigma_phi_i / (4 pi f_i), and for the unwrapped range
// sigma = 1 / sqrt(sum 1 / sigma_r_i^2) (times dd/dh with an offset emitter).
// `range_sigma` is that sigma and `confidence` = erf(tau / (sqrt(2) sigma)), the
// probability under this model that the error is within +-tau (confidence_tolerance_m)
// given a correct unwrapping: it grows with amplitude and falls with offset.
//
// Invalid pixels (range = NaN, range_sigma = NaN, confidence = 0, valid = 0, the reasons
// in invalid_reason): NaN rather than the ground truth's +inf, because +inf means "no
// surface" and an invalid estimate means "not measured".

#include "estimators/tof/cw_demodulation.h"
#include "estimators/tof/phase_unwrapping.h"
#include "estimators/tof/tof_frame.h"
#include "sim/frame.h"

#include <cstdint>
#include <optional>
#include <vector>

namespace depthsim::estimators::tof {

/// The estimator's options; each names its CLI flag.
struct TofEstimatorOptions {
    double min_amplitude_e = 10.0;         ///< --min-amplitude: invalid if any A_i is below, e-
    std::optional<double> max_range_m;     ///< --max-range (see UnwrapOptions)
    std::optional<double> max_residual_m;  ///< --max-residual (see UnwrapOptions)
    std::optional<double> flying_pixel_threshold_m;  ///< --flying-pixels T, m; off if absent
    double confidence_tolerance_m = 0.01;            ///< --confidence-tolerance tau, m
};

/// Bits of the `invalid_reason` channel.
enum InvalidReason : std::uint32_t {
    kLowAmplitude = 1,    ///< some frequency's amplitude < min_amplitude_e (or 0)
    kSaturated = 2,       ///< some tap >= the calibration's saturation_dn
    kUnwrapResidual = 4,  ///< the frequencies disagree by more than max_residual_m
    kOutOfRange = 8,      ///< result >= max_range_m, or no positive range fits
    kFlyingPixel = 16,    ///< removed by the flying-pixel filter
    kNoRay = 32,          ///< no ray of the lens model reaches the pixel (emitter offset)
};

/// The estimator for one calibration; immutable, estimate() may run on many threads.
class CwTofEstimator {
  public:
    /// Validates `options` against `calibration`; throws sim::UsageError naming the flag.
    CwTofEstimator(const TofCalibration& calibration, const TofEstimatorOptions& options);

    /// The estimate of `frame` (which must have this calibration) as a frame of the
    /// channels above; its metadata is the output sidecar (method, parameters, input,
    /// camera, statistics). Pixels are independent and the one neighbourhood step (the
    /// flying-pixel filter) is serial: no result depends on the thread count.
    sim::Frame estimate(const TofFrame& frame) const;

    /// The unwrapping search in use (its ranges, limits and candidate count).
    const PhaseUnwrapper& unwrapper() const { return m_unwrapper; }
    /// The demodulator in use.
    const CwDemodulator& demodulator() const { return m_demodulator; }

  private:
    struct PixelResult;
    PixelResult estimate_pixel(const TofFrame& frame, std::size_t pixel) const;
    std::vector<PixelResult> estimate_pixels(const TofFrame& frame) const;
    /// Invalidates the pixels the flying-pixel filter finds (a serial pass).
    void remove_flying_pixels(const TofFrame& frame, std::vector<PixelResult>& results) const;
    /// Adds the channels listed in cw_tof_estimator.cpp, in that order, and the statistics.
    void add_channels(const std::vector<PixelResult>& results, sim::Frame& out) const;
    void add_frequency_channels(const std::vector<PixelResult>& results, sim::Frame& out) const;
    nlohmann::json describe(const TofFrame& frame) const;

    TofCalibration m_calibration;
    TofEstimatorOptions m_options;
    CwDemodulator m_demodulator;
    PhaseUnwrapper m_unwrapper;
};

}  // namespace depthsim::estimators::tof
