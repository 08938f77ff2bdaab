#pragma once
// The pulsed ToF range estimator: raw channels of a tof_pulsed frame and its sidecar
// in; range, range_sigma, confidence, signal, background, valid and invalid_reason out.
//
//   gated   raw = the frame (<frame>.exr): uint32 tof.gate<k> and tof.background (DN);
//           per pixel DN -> electrons (DN - black_level) / K, background subtraction and
//           the gate ratio (gated_ratio.h). signal, background in e-.
//   direct  raw = the histogram (<frame>_histogram.exr): float32 hist.b<bbbb> (counts);
//           optional Coates pile-up correction and the peak (spad_peak.h). signal in
//           counts (photons per frame after Coates), background in counts per bin.
// The arrival delay tau becomes the optical path c tau and then the range along the
// pixel's ray (range_from_path, offset_range.h: exact for an emitter beside the
// lens). range_sigma is the shot-noise standard deviation (read noise excluded) and
// confidence = erf(tolerance / (sqrt(2) range_sigma)), the probability under that model
// that the error is within +-tolerance.
//
// Invalid pixels have range = range_sigma = NaN, confidence = 0, valid = 0 and their
// reasons in invalid_reason: NaN rather than the ground truth's +inf, because +inf
// means "no surface" and an invalid estimate means "not measured".

#include "estimators/tof/spad_peak.h"
#include "sim/frame.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace depthsim::estimators::tof {

/// The estimator's options; each names the CLI flag it is meant for.
struct PulsedEstimatorOptions {
    double min_signal_e = 10.0;  ///< --min-signal (gated): background-subtracted e- in the pair
    double min_signal_counts =
        10.0;                       ///< --min-signal (direct): counts above background in the peak
    bool pileup_correction = true;  ///< --no-pileup-correction (direct): Coates off
    PeakRefinement refinement = PeakRefinement::kCentroid;  ///< --refine none|parabolic|centroid
    int half_window_bins = 0;  ///< --window (direct): centroid half window; 0 = from the pulse
    double confidence_tolerance_m = 0.01;  ///< --confidence-tolerance tau, m
};

/// Bits of the `invalid_reason` channel.
enum PulsedInvalidReason : std::uint32_t {
    kPulsedLowSignal = 1,    ///< signal below the minimum (or no return at all)
    kPulsedSaturated = 2,    ///< a gate or the background reached saturation (ADC top or full well)
    kPulsedOutOfWindow = 4,  ///< gated: ratio at 0 or 1; direct: peak in the first/last bin
    kPulsedNoRay = 8,        ///< no lens ray reaches the pixel (emitter offset) or no range fits
};

/// Estimates range from `raw` (see above) with `metadata` its sidecar, read from `file`
/// (named in errors). Throws sim::ConfigError naming the file and JSON path for a bad
/// sidecar or a missing/mistyped channel, sim::UsageError naming the flag for bad
/// options. Pixels are independent: the result does not depend on thread count. The
/// returned frame's metadata is the output sidecar (method, options, calibration).
sim::Frame estimate_pulsed(const sim::Frame& raw, const nlohmann::json& metadata,
                           const std::string& file, const PulsedEstimatorOptions& options);

}  // namespace depthsim::estimators::tof
