#include "estimators/scoring/report_data.h"

#include "sim/error.h"
#include "sim/preview.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>

namespace depthsim::estimators::scoring {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double number_or_nan(const nlohmann::json& bin, const char* key) {
    const auto it = bin.find(key);
    return it != bin.end() && it->is_number() ? it->get<double>() : kNaN;
}

double first_number(const nlohmann::json& bin, std::initializer_list<const char*> keys) {
    for (const char* key : keys) {
        const double v = number_or_nan(bin, key);
        if (!std::isnan(v)) return v;
    }
    return kNaN;
}

}  // namespace

double error_limit(std::span<const float> signed_error) {
    std::vector<float> magnitude(signed_error.size());
    std::transform(signed_error.begin(), signed_error.end(), magnitude.begin(),
                   [](float e) { return std::abs(e); });
    const double limit = sim::percentile(magnitude, 0.99);
    return std::isfinite(limit) && limit > 0.0 ? limit : 1.0;
}

std::vector<DistanceBin> distance_bins_from_json(const nlohmann::json& score_json) {
    std::vector<DistanceBin> bins;
    if (!score_json.is_object()) return bins;
    const auto it = score_json.find("error_vs_distance");
    if (it == score_json.end() || !it->is_array()) return bins;
    for (const nlohmann::json& one : *it) {
        if (!one.is_object()) continue;
        DistanceBin bin;
        // "from"/"to" are in the map's unit; the contract also names from_m/to_m (from_px/to_px).
        bin.from = first_number(one, {"from", "from_m", "from_px"});
        bin.to = first_number(one, {"to", "to_m", "to_px"});
        const double pixels = number_or_nan(one, "pixels");
        bin.pixels = std::isfinite(pixels) ? static_cast<std::int64_t>(pixels) : 0;
        bin.mae = number_or_nan(one, "mae");
        bin.bias = number_or_nan(one, "bias");
        bin.rmse = number_or_nan(one, "rmse");
        bins.push_back(bin);
    }
    return bins;
}

std::vector<DistanceBin> distance_bins(std::span<const float> gt,
                                       std::span<const float> signed_error, int bins) {
    DS_CHECK(gt.size() == signed_error.size() && bins >= 1, "{} ground truth, {} errors, {} bins",
             gt.size(), signed_error.size(), bins);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < gt.size(); ++i) {
        if (!std::isfinite(gt[i]) || !std::isfinite(signed_error[i])) continue;
        lo = std::min(lo, static_cast<double>(gt[i]));
        hi = std::max(hi, static_cast<double>(gt[i]));
    }
    if (!(lo <= hi)) return {};
    if (lo == hi) bins = 1;
    const double width = lo == hi ? 1.0 : (hi - lo) / bins;
    std::vector<DistanceBin> out(static_cast<std::size_t>(bins));
    std::vector<double> sum_abs(out.size(), 0.0), sum(out.size(), 0.0), sum_sq(out.size(), 0.0);
    for (std::size_t i = 0; i < gt.size(); ++i) {
        if (!std::isfinite(gt[i]) || !std::isfinite(signed_error[i])) continue;
        const auto k = std::min(static_cast<std::size_t>((gt[i] - lo) / width), out.size() - 1);
        const double e = signed_error[i];
        ++out[k].pixels;
        sum_abs[k] += std::abs(e);
        sum[k] += e;
        sum_sq[k] += e * e;
    }
    for (std::size_t k = 0; k < out.size(); ++k) {
        out[k].from = lo + static_cast<double>(k) * width;
        out[k].to = k + 1 == out.size() ? hi : lo + static_cast<double>(k + 1) * width;
        const double n = static_cast<double>(out[k].pixels);
        out[k].mae = n > 0 ? sum_abs[k] / n : kNaN;
        out[k].bias = n > 0 ? sum[k] / n : kNaN;
        out[k].rmse = n > 0 ? std::sqrt(sum_sq[k] / n) : kNaN;
    }
    return out;
}

}  // namespace depthsim::estimators::scoring
