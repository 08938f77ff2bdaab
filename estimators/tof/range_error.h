#pragma once
// Scoring an estimated range against the ground-truth `range` channel of its input, over
// the estimate's valid pixels (finite range). Pixels whose truth is not finite (no
// surface) are counted apart and not scored. Serial and in pixel order, so the figures do
// not depend on the thread count.

#include <nlohmann/json.hpp>

#include <cstddef>
#include <span>
#include <string>

namespace depthsim::estimators::tof {

/// Error statistics of an estimate; the figures are NaN when no pixel is scored.
struct RangeErrorStats {
    std::size_t scored = 0;      ///< valid pixels with a finite truth
    std::size_t no_surface = 0;  ///< valid pixels whose truth is +inf (no surface)
    double median_abs_m = 0.0;   ///< median |estimate - truth|, m (mean of the two middle)
    double mean_abs_m = 0.0;     ///< mean |estimate - truth|, m
    double rmse_m = 0.0;         ///< sqrt(mean (estimate - truth)^2), m
    double bias_m = 0.0;         ///< mean (estimate - truth), m
    double max_abs_m = 0.0;      ///< largest |estimate - truth|, m
    double within_1cm = 0.0;     ///< share of scored pixels with |error| <= 0.01 m
};

/// Scores `estimate_m` against `truth_m` (same size, m); the valid pixels are those whose
/// estimate is finite.
RangeErrorStats score_range(std::span<const float> estimate_m, std::span<const float> truth_m);

/// The statistics as JSON (NaN figures as null): scored_pixels,
/// valid_pixels_without_surface, median_abs_error_m, mean_abs_error_m, rmse_m, bias_m,
/// max_abs_error_m, within_1cm.
nlohmann::json to_json(const RangeErrorStats& stats);

/// One line for the terminal: "median |error| 0.12 mm, mean 0.15 mm, RMSE 0.20 mm, 99.9%
/// within 1 cm over 700 valid pixels".
std::string summary(const RangeErrorStats& stats);

}  // namespace depthsim::estimators::tof
