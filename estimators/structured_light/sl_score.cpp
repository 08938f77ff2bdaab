#include "estimators/structured_light/sl_score.h"

#include "sim/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace depthsim::estimators::structured_light {

namespace {

// The q-quantile (0..1) of `values` (sorted in place), nearest rank.
double quantile(std::vector<double>& values, double q) {
    if (values.empty()) return std::nan("");
    std::sort(values.begin(), values.end());
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
    return values[std::min(values.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace

SlScore score_structured_light(const sim::Frame& estimate, const SlTruth& truth) {
    const std::size_t n = estimate.pixel_count();
    DS_CHECK(truth.proj_u.size() == n && truth.z_m.size() == n && truth.shadow.size() == n,
             "sizes");
    const auto u = estimate.floats("proj.u");
    const auto col = estimate.floats("proj.col");
    const auto z = estimate.floats("Z");
    const auto valid = estimate.uints("valid");
    SlScore s;
    std::size_t gray_ok = 0;
    std::size_t col_ok = 0;
    double u_sq = 0.0;
    double z_sq = 0.0;
    std::vector<double> rel;
    for (std::size_t p = 0; p < n; ++p) {
        if (truth.shadow[p] != 0.0f || !std::isfinite(truth.proj_u[p]) ||
            !std::isfinite(truth.z_m[p])) {
            continue;
        }
        ++s.lit_pixels;
        const double true_col = std::round(truth.proj_u[p]);
        if (std::isfinite(col[p]) && col[p] == true_col) ++gray_ok;
        if (valid[p] == 0) continue;
        ++s.valid_lit_pixels;
        if (std::round(u[p]) == true_col) ++col_ok;
        const double du = std::abs(static_cast<double>(u[p]) - truth.proj_u[p]);
        u_sq += du * du;
        s.u_max_px = std::max(s.u_max_px, du);
        const double dz = static_cast<double>(z[p]) - truth.z_m[p];
        z_sq += dz * dz;
        rel.push_back(std::abs(dz) / truth.z_m[p]);
    }
    const double lit = static_cast<double>(std::max<std::size_t>(s.lit_pixels, 1));
    s.gray_column_accuracy = static_cast<double>(gray_ok) / lit;
    s.column_accuracy = static_cast<double>(col_ok) / lit;
    s.valid_fraction = static_cast<double>(s.valid_lit_pixels) / lit;
    if (!rel.empty()) {
        const double count = static_cast<double>(rel.size());
        s.u_rms_px = std::sqrt(u_sq / count);
        s.z_rms_m = std::sqrt(z_sq / count);
        double sum = 0.0;
        for (double r : rel) sum += r;  // one thread, pixel order: deterministic
        s.z_mean_rel = sum / count;
        s.z_median_rel = quantile(rel, 0.5);
        s.z_p99_rel = quantile(rel, 0.99);
        s.z_max_rel = rel.back();
    }
    return s;
}

nlohmann::json to_json(const SlScore& s) {
    return {{"lit_pixels", s.lit_pixels},
            {"valid_lit_pixels", s.valid_lit_pixels},
            {"gray_column_accuracy", s.gray_column_accuracy},
            {"column_accuracy", s.column_accuracy},
            {"valid_fraction", s.valid_fraction},
            {"u_rms_px", s.u_rms_px},
            {"u_max_px", s.u_max_px},
            {"z_mean_abs_rel", s.z_mean_rel},
            {"z_median_abs_rel", s.z_median_rel},
            {"z_p99_abs_rel", s.z_p99_rel},
            {"z_max_abs_rel", s.z_max_rel},
            {"z_rms_m", s.z_rms_m}};
}

std::string summary(const SlScore& s) {
    return fmt::format(
        "{} lit pixels: Gray column = round(proj.u) on {:.3f}%, final column on {:.3f}%, valid "
        "{:.3f}%; proj.u rms {:.4f} px; |dZ|/Z mean {:.3g}, median {:.3g}, p99 {:.3g}, max {:.3g}",
        s.lit_pixels, 100.0 * s.gray_column_accuracy, 100.0 * s.column_accuracy,
        100.0 * s.valid_fraction, s.u_rms_px, s.z_mean_rel, s.z_median_rel, s.z_p99_rel,
        s.z_max_rel);
}

}  // namespace depthsim::estimators::structured_light
