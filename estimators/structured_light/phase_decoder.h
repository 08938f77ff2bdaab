#pragma once
// N-step phase-shift decoding, unwrapped by the Gray code: sub-pixel projector
// coordinates per camera pixel.
//
// The projected fringes are 0.5 + 0.5 cos(2 pi x / p - delta_n), delta_n = 2 pi n / N, so
// a pixel records I_n = A + B cos(phi - delta_n). The least-squares phase (for equally
// spaced steps) is phi = atan2(sum I_n sin delta_n, sum I_n cos delta_n), the fringe
// amplitude B = (2 / N) |sum I_n exp(i delta_n)|, and the wrapped coordinate
// x_w = p phi / (2 pi) in [0, p).
//
// Unwrapping: x = x_w + p round((g - x_w) / p), where g is the coarser estimate (the
// Gray-code index for the longest period, then each unwrapped period for the next shorter
// one). Rounding the difference, rather than taking floor(g / p), picks the period whose
// x lies nearest g, so a Gray index one off at a period boundary still unwraps correctly.
// A pixel is refused when B < modulation_sigmas * sigma_B (sigma_B = sigma_I sqrt(2 / N))
// at any period (kLowModulation), or when |x - g| > max_gray_mismatch_px (kPhaseMismatch).

#include "estimators/structured_light/gray_decoder.h"
#include "estimators/structured_light/sl_calibration.h"
#include "sensors/structured_light/patterns.h"

#include <span>
#include <vector>

namespace depthsim::estimators::structured_light {

/// The step images of one period of one axis.
struct PhasePeriod {
    double period_px = 16.0;
    std::vector<int> steps;  ///< plane indices of steps n = 0 .. N-1
};

/// Phase periods of one axis, longest first (the unwrapping order).
struct PhaseAxisLayout {
    std::vector<PhasePeriod> periods;
};

struct PhaseLayout {
    PhaseAxisLayout columns;
    PhaseAxisLayout rows;
};

/// Finds the phase-shift images of `stack` by name (the first phase_shift sequence of
/// each period and axis).
PhaseLayout phase_layout(const sensors::PatternStack& stack);

struct PhaseDecodeOptions {
    double modulation_sigmas = 3.0;     ///< fringe amplitude must exceed this many sigma_B
    double max_gray_mismatch_px = 1.0;  ///< |unwrapped - Gray index| limit, projector px
};

/// Unwrapped projector coordinates of one axis (NaN where refused), updating `reason`
/// (only pixels still kValid are decoded). `gray_index` is the Gray-code index (-1 where
/// refused).
std::vector<float> decode_phase(std::span<const std::span<const float>> planes, int width,
                                int height, const PhaseAxisLayout& layout,
                                std::span<const std::int32_t> gray_index, const PixelNoise& noise,
                                const PhaseDecodeOptions& options, std::span<DecodeReason> reason);

}  // namespace depthsim::estimators::structured_light
