#pragma once
// The numbers the report's pictures and plots are drawn from, derived from a score: the
// colour scale of the signed error and the error-vs-distance bins.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace depthsim::estimators::scoring {

/// The half-width L of the signed-error colour scale and histogram, [-L, L]: the 99th
/// percentile of |error| over the finite errors (sim::percentile), so a few outliers do not
/// wash the map out; 1 if there is none or it is 0.
double error_limit(std::span<const float> signed_error);

/// One distance bin of the error-vs-distance plot: ground truth in [from, to), in the map's
/// unit (m for depth and range, px for disparity).
struct DistanceBin {
    double from = 0.0;
    double to = 0.0;
    std::int64_t pixels = 0;
    double mae = 0.0;   // mean |error|; NaN if the bin is empty
    double bias = 0.0;  // mean signed error; NaN if empty
    double rmse = 0.0;  // sqrt(mean error^2); NaN if empty
};

/// The bins of a score's JSON "error_vs_distance" array (keys from, to — in the map's unit,
/// m or px; else from_m/to_m or from_px/to_px — pixels, mae, bias, rmse; a null or missing
/// value is NaN); empty if the key is absent or not an array.
std::vector<DistanceBin> distance_bins_from_json(const nlohmann::json& score_json);

/// `bins` equal bins of the finite ground truth `gt` between its minimum and maximum (the last
/// bin includes the maximum), over pixels whose signed error is finite, with each bin's MAE,
/// bias and RMSE (sums in pixel order, in double). Empty if no pixel has both. Sizes must match.
std::vector<DistanceBin> distance_bins(std::span<const float> gt,
                                       std::span<const float> signed_error, int bins);

}  // namespace depthsim::estimators::scoring
