// Range error statistics against ground truth (see range_error.h). The median is that of
// the sorted absolute errors (mean of the two middle values for an even count); sums run
// in pixel order in double precision.

#include "estimators/tof/range_error.h"

#include "sim/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace depthsim::estimators::tof {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json number_or_null(double x) {
    return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
}

}  // namespace

RangeErrorStats score_range(std::span<const float> estimate_m, std::span<const float> truth_m) {
    DS_CHECK(estimate_m.size() == truth_m.size(), "{} estimates, {} truths", estimate_m.size(),
             truth_m.size());
    RangeErrorStats s;
    std::vector<double> abs_errors;
    double sum = 0.0, sum_abs = 0.0, sum_sq = 0.0;
    std::size_t within = 0;
    for (std::size_t p = 0; p < estimate_m.size(); ++p) {
        if (!std::isfinite(estimate_m[p])) continue;
        if (!std::isfinite(truth_m[p])) {
            ++s.no_surface;
            continue;
        }
        const double e = static_cast<double>(estimate_m[p]) - static_cast<double>(truth_m[p]);
        abs_errors.push_back(std::abs(e));
        sum += e;
        sum_abs += std::abs(e);
        sum_sq += e * e;
        within += std::abs(e) <= 0.01 ? 1 : 0;
    }
    s.scored = abs_errors.size();
    if (s.scored == 0) {
        s.median_abs_m = s.mean_abs_m = s.rmse_m = s.bias_m = s.max_abs_m = s.within_1cm = kNaN;
        return s;
    }
    const double n = static_cast<double>(s.scored);
    std::sort(abs_errors.begin(), abs_errors.end());
    const std::size_t mid = s.scored / 2;
    s.median_abs_m =
        s.scored % 2 == 1 ? abs_errors[mid] : 0.5 * (abs_errors[mid - 1] + abs_errors[mid]);
    s.mean_abs_m = sum_abs / n;
    s.rmse_m = std::sqrt(sum_sq / n);
    s.bias_m = sum / n;
    s.max_abs_m = abs_errors.back();
    s.within_1cm = static_cast<double>(within) / n;
    return s;
}

nlohmann::json to_json(const RangeErrorStats& s) {
    return {{"scored_pixels", s.scored},
            {"valid_pixels_without_surface", s.no_surface},
            {"median_abs_error_m", number_or_null(s.median_abs_m)},
            {"mean_abs_error_m", number_or_null(s.mean_abs_m)},
            {"rmse_m", number_or_null(s.rmse_m)},
            {"bias_m", number_or_null(s.bias_m)},
            {"max_abs_error_m", number_or_null(s.max_abs_m)},
            {"within_1cm", number_or_null(s.within_1cm)}};
}

std::string summary(const RangeErrorStats& s) {
    if (s.scored == 0) return "no valid pixel with a ground-truth surface to score";
    return fmt::format(
        "median |error| {:.3g} mm, mean {:.3g} mm, RMSE {:.3g} mm, {:.1f}% within 1 cm over {} "
        "valid pixels",
        s.median_abs_m * 1e3, s.mean_abs_m * 1e3, s.rmse_m * 1e3, s.within_1cm * 100.0, s.scored);
}

}  // namespace depthsim::estimators::tof
