// Metrics of one region (definitions in score_metrics.h).

#include "estimators/scoring/score_metrics.h"

#include "sim/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace depthsim::estimators::scoring {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// JSON null for NaN (no pixel to average over), the number otherwise.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

double percent(std::size_t part, std::size_t whole) {
    return whole == 0 ? kNaN : 100.0 * static_cast<double>(part) / static_cast<double>(whole);
}

// Sums in pixel order (one thread), so the result never depends on scheduling.
double mean_of(const RegionSamples& s, auto&& term) {
    if (s.pred.empty()) return kNaN;
    double sum = 0.0;
    for (std::size_t i = 0; i < s.pred.size(); ++i) sum += term(s.pred[i], s.gt[i]);
    return sum / static_cast<double>(s.pred.size());
}

std::vector<double> sorted_abs_errors(const RegionSamples& s) {
    std::vector<double> e(s.pred.size());
    for (std::size_t i = 0; i < e.size(); ++i) e[i] = std::abs(s.pred[i] - s.gt[i]);
    std::sort(e.begin(), e.end());
    return e;
}

void add_quantiles(const RegionSamples& s, const char* suffix, nlohmann::json& out) {
    const std::vector<double> e = sorted_abs_errors(s);
    for (int q : {50, 90, 95, 99})
        out[fmt::format("A{}{}", q, suffix)] = number(nearest_rank(e, q / 100.0));
}

void add_disparity(const RegionSamples& s, const ScoreOptions& o, nlohmann::json& out) {
    const double invalid = percent(s.invalid, s.evaluated);
    double main_total = kNaN;
    for (std::size_t t = 0; t < o.bad_thresholds_px.size(); ++t) {
        const double delta = o.bad_thresholds_px[t];
        std::size_t bad = 0;
        for (std::size_t i = 0; i < s.pred.size(); ++i)
            bad += std::abs(s.pred[i] - s.gt[i]) > delta;
        out[bad_key(delta)] = number(percent(bad, s.evaluated));
        const double total = percent(bad + s.invalid, s.evaluated);
        out["total_" + bad_key(delta)] = number(total);
        if (t == 0 || delta == 2.0) main_total = total;
    }
    out["invalid"] = number(invalid);
    out["total_bad"] = number(main_total);
    out["avgerr"] = number(mean_of(s, [](double p, double g) { return std::abs(p - g); }));
    out["rms"] =
        number(std::sqrt(mean_of(s, [](double p, double g) { return (p - g) * (p - g); })));
    add_quantiles(s, "", out);
    out["bias_px"] = number(mean_of(s, [](double p, double g) { return p - g; }));
}

void add_depth(const RegionSamples& s, nlohmann::json& out) {
    out["mae_m"] = number(mean_of(s, [](double p, double g) { return std::abs(p - g); }));
    out["rmse_m"] =
        number(std::sqrt(mean_of(s, [](double p, double g) { return (p - g) * (p - g); })));
    out["abs_rel"] = number(mean_of(s, [](double p, double g) { return std::abs(p - g) / g; }));
    out["sq_rel_m"] = number(mean_of(s, [](double p, double g) { return (p - g) * (p - g) / g; }));
    out["rmse_log"] = number(std::sqrt(mean_of(s, [](double p, double g) {
        const double d = std::log(p) - std::log(g);
        return d * d;
    })));
    const char* names[] = {"delta_1.25", "delta_1.25^2", "delta_1.25^3"};
    for (int k = 1; k <= 3; ++k) {
        const double limit = std::pow(1.25, k);
        std::size_t within = 0;
        for (std::size_t i = 0; i < s.pred.size(); ++i) {
            within += std::max(s.pred[i] / s.gt[i], s.gt[i] / s.pred[i]) < limit;
        }
        out[names[k - 1]] = number(percent(within, s.pred.size()));
    }
    out["bias_m"] = number(mean_of(s, [](double p, double g) { return p - g; }));
    add_quantiles(s, "_m", out);
}

void add_flying(const RegionSamples& s, const ScoreMap& gt, const ScoreOptions& o,
                nlohmann::json& out) {
    std::size_t edges = 0, flying = 0;
    for (std::size_t k = 0; k < s.index.size(); ++k) {
        const int x = static_cast<int>(s.index[k] % gt.width);
        const int y = static_cast<int>(s.index[k] / gt.width);
        double lo = std::numeric_limits<double>::infinity(), hi = -lo, nearest = lo;
        for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
                const int u = x + dx, v = y + dy;
                if (u < 0 || v < 0 || u >= gt.width || v >= gt.height) continue;
                const float g = gt.values[static_cast<std::size_t>(v) * gt.width + u];
                if (!gt_known(o.kind, g)) continue;
                lo = std::min(lo, static_cast<double>(g));
                hi = std::max(hi, static_cast<double>(g));
                nearest = std::min(nearest, std::abs(s.pred[k] - g));
            }
        }
        if (hi - lo <= o.flying_edge_gap_m) continue;
        ++edges;
        flying += nearest > o.flying_tolerance_m;
    }
    out["edge_pixels"] = edges;
    out["flying_pixels"] = number(percent(flying, edges));
}

void add_wrap(const RegionSamples& s, const ScoreOptions& o, nlohmann::json& out) {
    const double r = o.ambiguity_range_m;
    const double tol = o.wrap_tolerance_m > 0.0 ? o.wrap_tolerance_m : 0.05 * r;
    std::size_t wrapped = 0;
    for (std::size_t i = 0; i < s.pred.size(); ++i) {
        const double e = std::abs(s.pred[i] - s.gt[i]);
        const double k = std::round(e / r);
        wrapped += k >= 1.0 && std::abs(e - k * r) <= tol;
    }
    out["wrap_around"] = number(percent(wrapped, s.pred.size()));
}

}  // namespace

bool gt_known(MapKind kind, float g) {
    return std::isfinite(g) && (kind == MapKind::kDisparity || g > 0.0f);
}

bool pred_valid(MapKind kind, float p) {
    return std::isfinite(p) && (kind == MapKind::kDisparity || p > 0.0f);
}

double scored_prediction(double p, const ScoreOptions& o) {
    if (o.kind != MapKind::kDisparity) return p;
    // evaldisp: "d = __max(0, __min(maxd, d))" for valid d, maxdisp defaulting to 99999,
    // then "if (valid && rounddisp) d = round(d)".
    const double maxd = o.clip_disparity_px > 0.0 ? o.clip_disparity_px : 99999.0;
    const double d = std::max(0.0, std::min(maxd, p));
    return o.round_disparity ? std::round(d) : d;
}

RegionSamples collect(const ScoreMap& pred, const ScoreMap& gt,
                      const std::vector<std::uint8_t>& include, const ScoreOptions& o) {
    DS_CHECK(pred.values.size() == gt.values.size() && include.size() == gt.values.size(),
             "sizes {} {} {}", pred.values.size(), gt.values.size(), include.size());
    RegionSamples s;
    for (std::size_t i = 0; i < gt.values.size(); ++i) {
        // evaldisp: "if (gt == INFINITY) continue;" and "mask.Pixel(x, y, 0) != 255" -> skip.
        if (include[i] == 0 || !gt_known(o.kind, gt.values[i])) continue;
        ++s.evaluated;
        if (!pred_valid(o.kind, pred.values[i])) {  // evaldisp: "valid = (d != INFINITY)"
            ++s.invalid;
            continue;
        }
        s.pred.push_back(scored_prediction(pred.values[i], o));
        s.gt.push_back(gt.values[i]);
        s.index.push_back(i);
    }
    return s;
}

double nearest_rank(const std::vector<double>& sorted, double q) {
    if (sorted.empty()) return kNaN;
    const auto n = static_cast<double>(sorted.size());
    const auto rank = static_cast<std::size_t>(std::max(1.0, std::ceil(q * n - 1e-9)));
    return sorted[std::min(rank, sorted.size()) - 1];
}

std::string bad_key(double threshold_px) {
    if (threshold_px == std::floor(threshold_px)) return fmt::format("bad_{:.1f}", threshold_px);
    return fmt::format("bad_{}", threshold_px);
}

nlohmann::json region_metrics(const RegionSamples& s, const ScoreMap& gt, const ScoreOptions& o) {
    nlohmann::json out = nlohmann::json::object();
    out["pixels"] = s.evaluated;
    out["valid_pixels"] = s.pred.size();
    if (o.kind == MapKind::kDisparity) {
        add_disparity(s, o, out);
    } else {
        out["invalid"] = number(percent(s.invalid, s.evaluated));
        add_depth(s, out);
        add_flying(s, gt, o, out);
        if (o.ambiguity_range_m > 0.0) add_wrap(s, o, out);
    }
    out["completeness"] = number(percent(s.pred.size(), s.evaluated));
    return out;
}

}  // namespace depthsim::estimators::scoring
