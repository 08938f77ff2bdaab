// Middlebury-style disparity error statistics (see disparity_error.h).

#include "estimators/stereo/disparity_error.h"

#include "sim/error.h"

#include <fmt/format.h>

#include <cmath>

namespace depthsim::estimators::stereo {

DisparityErrorStats score_disparity(std::span<const float> estimate, std::span<const float> truth,
                                    std::span<const float> mask) {
    DS_CHECK(estimate.size() == truth.size() && (mask.empty() || mask.size() == truth.size()),
             "sizes {} {} {}", estimate.size(), truth.size(), mask.size());
    DisparityErrorStats s;
    std::size_t bad[4] = {0, 0, 0, 0};
    constexpr double kThresholds[4] = {0.5, 1.0, 2.0, 4.0};
    double sum = 0.0, sum2 = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
        if (!std::isfinite(truth[i]) || (!mask.empty() && !(mask[i] > 0.5f))) continue;
        ++s.scored_pixels;
        if (!std::isfinite(estimate[i])) {
            ++s.invalid_pixels;
            for (std::size_t& b : bad) ++b;
            continue;
        }
        const double e = std::abs(static_cast<double>(estimate[i]) - truth[i]);
        sum += e;
        sum2 += e * e;
        for (int k = 0; k < 4; ++k) bad[k] += e > kThresholds[k] ? 1 : 0;
    }
    if (s.scored_pixels == 0) return s;
    const double n = static_cast<double>(s.scored_pixels);
    s.bad_0_5 = bad[0] / n;
    s.bad_1 = bad[1] / n;
    s.bad_2 = bad[2] / n;
    s.bad_4 = bad[3] / n;
    const std::size_t valid = s.scored_pixels - s.invalid_pixels;
    if (valid > 0) {
        s.average_error_px = sum / valid;
        s.rms_error_px = std::sqrt(sum2 / valid);
    }
    return s;
}

nlohmann::json to_json(const DisparityErrorStats& s) {
    return {{"scored_pixels", s.scored_pixels},
            {"invalid_pixels", s.invalid_pixels},
            {"bad_0.5", s.bad_0_5},
            {"bad_1", s.bad_1},
            {"bad_2", s.bad_2},
            {"bad_4", s.bad_4},
            {"average_error_px", s.average_error_px},
            {"rms_error_px", s.rms_error_px}};
}

std::string summary(const DisparityErrorStats& s) {
    return fmt::format(
        "bad-0.5 {:.2f}%, bad-1 {:.2f}%, bad-2 {:.2f}%, bad-4 {:.2f}%, avg error {:.3f} px, "
        "RMS {:.3f} px over {} pixels ({} without an estimate)",
        100 * s.bad_0_5, 100 * s.bad_1, 100 * s.bad_2, 100 * s.bad_4, s.average_error_px,
        s.rms_error_px, s.scored_pixels, s.invalid_pixels);
}

}  // namespace depthsim::estimators::stereo
