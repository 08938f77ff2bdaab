#pragma once
// Scoring a disparity map against ground truth, Middlebury-style: over the pixels of a mask
// (e.g. `mask.nonocc`) with a finite ground truth, bad-t = the fraction whose estimate is
// invalid (non-finite) or off by more than t px; the average error is over the valid
// estimates only.

#include <nlohmann/json.hpp>

#include <span>
#include <string>
#include <vector>

namespace depthsim::estimators::stereo {

/// Error statistics of an estimate.
struct DisparityErrorStats {
    std::size_t scored_pixels = 0;   ///< pixels in the mask with a finite ground truth
    std::size_t invalid_pixels = 0;  ///< of those, without an estimate (counted as bad)
    double bad_0_5 = 0.0;            ///< fractions in [0, 1]
    double bad_1 = 0.0;
    double bad_2 = 0.0;
    double bad_4 = 0.0;
    double average_error_px = 0.0;  ///< mean |d - d_gt| over scored pixels with an estimate
    double rms_error_px = 0.0;
};

/// Scores `estimate` against `truth` (px, +inf = no surface) over the pixels where `mask` is
/// > 0.5 (all pixels when `mask` is empty); every span has the same length (checked).
DisparityErrorStats score_disparity(std::span<const float> estimate, std::span<const float> truth,
                                    std::span<const float> mask);

/// The statistics as JSON (keys as the struct's fields, bad-t as "bad_0.5", ...).
nlohmann::json to_json(const DisparityErrorStats& stats);

/// One line: "bad-0.5 3.1%, bad-1 1.2%, bad-2 0.8%, bad-4 0.5%, avg error 0.21 px, RMS 0.6 px
/// over N pixels (M without an estimate)".
std::string summary(const DisparityErrorStats& stats);

}  // namespace depthsim::estimators::stereo
