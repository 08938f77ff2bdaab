// Scoring over regions (see score.h; metric definitions in score_metrics.h).

#include "estimators/scoring/score.h"

#include "estimators/scoring/score_metrics.h"
#include "sim/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace depthsim::estimators::scoring {

namespace {

constexpr float kNaNF = std::numeric_limits<float>::quiet_NaN();

// 1 inside the border and right of the left strip (`strip_px` columns), else 0.
std::vector<std::uint8_t> frame_region(int width, int height, int border_px, int strip_px) {
    std::vector<std::uint8_t> out(static_cast<std::size_t>(width) * height, 0);
    const int x0 = std::max(border_px, strip_px);
    for (int y = border_px; y < height - border_px; ++y) {
        for (int x = x0; x < width - border_px; ++x)
            out[static_cast<std::size_t>(y) * width + x] = 1;
    }
    return out;
}

std::vector<std::uint8_t> intersect(const std::vector<std::uint8_t>& a,
                                    const std::vector<std::uint8_t>& b) {
    std::vector<std::uint8_t> out(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) out[i] = a[i] != 0 && b[i] != 0 ? 1 : 0;
    return out;
}

nlohmann::json score_regions(const ScoreMap& pred, const ScoreMap& gt,
                             std::span<const ScoreMask> masks, const ScoreOptions& o,
                             const std::vector<std::uint8_t>& region) {
    nlohmann::json out = nlohmann::json::object();
    out["all"] = region_metrics(collect(pred, gt, region, o), gt, o);
    for (const ScoreMask& m : masks) {
        out[m.name] = region_metrics(collect(pred, gt, intersect(region, m.include), o), gt, o);
    }
    return out;
}

std::vector<double> bin_edges(const RegionSamples& s, const ScoreOptions& o) {
    if (!o.distance_bin_edges_m.empty()) return o.distance_bin_edges_m;
    if (s.gt.empty()) return {};
    const auto [lo, hi] = std::minmax_element(s.gt.begin(), s.gt.end());
    const int bins = std::max(1, o.distance_bins);
    std::vector<double> edges(bins + 1);
    for (int b = 0; b <= bins; ++b) edges[b] = *lo + (*hi - *lo) * b / bins;
    edges[bins] = *hi;
    return edges;
}

// Error vs ground-truth distance (disparity: vs GT disparity) over the valid pixels of "all";
// bin b holds g in [edge_b, edge_b+1), the last bin also its upper edge.
nlohmann::json error_vs_distance(const ScoreMap& pred, const ScoreMap& gt, const ScoreOptions& o,
                                 const std::vector<std::uint8_t>& region) {
    const RegionSamples s = collect(pred, gt, region, o);
    const std::vector<double> edges = bin_edges(s, o);
    const std::string unit = unit_of(o.kind);
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
        const bool last = b + 2 == edges.size();
        std::size_t n = 0;
        double sum_abs = 0.0, sum = 0.0, sum_sq = 0.0;
        for (std::size_t i = 0; i < s.gt.size(); ++i) {
            const double g = s.gt[i];
            if (g < edges[b] || g > edges[b + 1] || (g == edges[b + 1] && !last)) continue;
            const double e = s.pred[i] - g;
            ++n;
            sum_abs += std::abs(e);
            sum += e;
            sum_sq += e * e;
        }
        nlohmann::json bin = {{"from", edges[b]},
                              {"to", edges[b + 1]},
                              {"from_" + unit, edges[b]},
                              {"to_" + unit, edges[b + 1]},
                              {"pixels", n}};
        bin["mae"] = n ? nlohmann::json(sum_abs / n) : nullptr;
        bin["bias"] = n ? nlohmann::json(sum / n) : nullptr;
        bin["rmse"] = n ? nlohmann::json(std::sqrt(sum_sq / n)) : nullptr;
        out.push_back(bin);
    }
    return out;
}

std::string csv_field(const std::string& text) {
    if (text.find_first_of(",\"\n") == std::string::npos) return text;
    std::string out = "\"";
    for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

std::string csv_value(const nlohmann::json& v) {
    if (v.is_null()) return "";
    if (v.is_number_float()) return fmt::format("{:.9g}", v.get<double>());
    return v.dump();
}

void add_csv(const nlohmann::json& blocks, const std::vector<std::string>& order,
             const std::vector<std::string>& names, const std::string& prefix, ScoreResult& r) {
    for (const std::string& mask : order) {
        for (const std::string& metric : names) {
            r.csv_header += "," + csv_field(prefix + mask + "." + metric);
            r.csv_row += "," + csv_value(blocks.at(mask).value(metric, nlohmann::json()));
        }
    }
}

nlohmann::json options_json(const ScoreOptions& o) {
    nlohmann::json out = {{"border_px", o.border_px}, {"max_disparity", o.max_disparity}};
    if (o.kind == MapKind::kDisparity) {
        out["bad_thresholds_px"] = o.bad_thresholds_px;
        out["clip_disparity_px"] = o.clip_disparity_px > 0.0 ? o.clip_disparity_px : 99999.0;
        out["round_disparity"] = o.round_disparity;
    } else {
        out["flying_edge_gap_m"] = o.flying_edge_gap_m;
        out["flying_tolerance_m"] = o.flying_tolerance_m;
    }
    return out;
}

// The ToF summary: the ambiguity range and wrap tolerance scored against, and the bias
// over the multipath mask "mpi".
nlohmann::json tof_json(const nlohmann::json& masks, const ScoreOptions& o) {
    nlohmann::json tof = nlohmann::json::object();
    if (o.ambiguity_range_m > 0.0) {
        tof["ambiguity_range_m"] = o.ambiguity_range_m;
        tof["wrap_tolerance_m"] =
            o.wrap_tolerance_m > 0.0 ? o.wrap_tolerance_m : 0.05 * o.ambiguity_range_m;
    }
    if (masks.contains("mpi")) {
        tof["multipath_bias_m"] = masks.at("mpi").value("bias_m", nlohmann::json());
        tof["multipath_pixels"] = masks.at("mpi").at("valid_pixels");
    }
    return tof;
}

// prediction - ground truth at the pixels scored in `region`, NaN elsewhere.
std::vector<float> signed_error(const ScoreMap& pred, const ScoreMap& gt, const ScoreOptions& o,
                                const std::vector<std::uint8_t>& region) {
    std::vector<float> out(gt.values.size(), kNaNF);
    const RegionSamples all = collect(pred, gt, region, o);
    for (std::size_t k = 0; k < all.index.size(); ++k) {
        out[all.index[k]] = static_cast<float>(all.pred[k] - all.gt[k]);
    }
    return out;
}

void check_inputs(const ScoreMap& pred, const ScoreMap& gt, std::span<const ScoreMask> masks,
                  const ScoreOptions& o) {
    check_same_size(pred, gt);
    for (const ScoreMask& m : masks) {
        if (m.include.size() != gt.values.size()) {
            throw sim::ConfigError("--mask " + m.name, "",
                                   fmt::format("has {} pixels, expected {} x {}", m.include.size(),
                                               gt.width, gt.height));
        }
        if (m.name == "all") throw sim::ConfigError("--mask all", "", "\"all\" is always scored");
        for (const ScoreMask& other : masks) {
            if (&other != &m && other.name == m.name) {
                throw sim::ConfigError("--mask " + m.name, "", "given twice");
            }
        }
    }
    DS_CHECK(o.border_px >= 0 && o.max_disparity >= 0 && o.ambiguity_range_m >= 0.0,
             "options border {} max_disparity {} ambiguity {}", o.border_px, o.max_disparity,
             o.ambiguity_range_m);
}

}  // namespace

std::vector<std::string> metric_names(const ScoreOptions& o) {
    std::vector<std::string> names = {"pixels", "valid_pixels"};
    if (o.kind == MapKind::kDisparity) {
        for (double t : o.bad_thresholds_px) names.push_back(bad_key(t));
        names.push_back("invalid");
        names.push_back("total_bad");
        for (double t : o.bad_thresholds_px) names.push_back("total_" + bad_key(t));
        for (const char* n : {"avgerr", "rms", "A50", "A90", "A95", "A99", "bias_px"})
            names.push_back(n);
    } else {
        for (const char* n : {"invalid", "mae_m", "rmse_m", "abs_rel", "sq_rel_m", "rmse_log",
                              "delta_1.25", "delta_1.25^2", "delta_1.25^3", "bias_m", "A50_m",
                              "A90_m", "A95_m", "A99_m", "edge_pixels", "flying_pixels"}) {
            names.push_back(n);
        }
        if (o.ambiguity_range_m > 0.0) names.push_back("wrap_around");
    }
    names.push_back("completeness");
    return names;
}

void check_same_size(const ScoreMap& pred, const ScoreMap& gt) {
    if (pred.width != gt.width || pred.height != gt.height) {
        throw sim::ConfigError(
            pred.source, "",
            fmt::format("prediction is {} x {}, expected the ground truth's "
                        "{} x {} ({})",
                        pred.width, pred.height, gt.width, gt.height, gt.source));
    }
}

ScoreResult score(const ScoreMap& pred, const ScoreMap& gt, std::span<const ScoreMask> masks,
                  const ScoreOptions& o) {
    check_inputs(pred, gt, masks, o);
    const std::vector<std::uint8_t> region = frame_region(gt.width, gt.height, o.border_px, 0);
    std::vector<std::string> order = {"all"};
    for (const ScoreMask& m : masks) order.push_back(m.name);

    ScoreResult r;
    nlohmann::json& j = r.json;
    j["kind"] = to_string(o.kind);
    j["unit"] = unit_of(o.kind);
    j["prediction"] = pred.source;
    j["ground_truth"] = gt.source;
    j["width"] = gt.width;
    j["height"] = gt.height;
    j["pixels"] = gt.values.size();
    j["mask_order"] = order;
    j["options"] = options_json(o);
    j["masks"] = score_regions(pred, gt, masks, o, region);
    if (o.max_disparity > 0) {
        const auto no_strip = frame_region(gt.width, gt.height, o.border_px, o.max_disparity);
        j["without_left_strip"] = {{"columns", o.max_disparity},
                                   {"masks", score_regions(pred, gt, masks, o, no_strip)}};
    }
    j["error_vs_distance"] = error_vs_distance(pred, gt, o, region);
    if (o.ambiguity_range_m > 0.0 || j["masks"].contains("mpi")) j["tof"] = tof_json(j["masks"], o);
    r.signed_error = signed_error(pred, gt, o, region);

    r.csv_header = "prediction,ground_truth,kind";
    r.csv_row = csv_field(pred.source) + "," + csv_field(gt.source) + "," + to_string(o.kind);
    const std::vector<std::string> names = metric_names(o);
    add_csv(j["masks"], order, names, "", r);
    if (o.max_disparity > 0) add_csv(j["without_left_strip"]["masks"], order, names, "nostrip.", r);
    return r;
}

}  // namespace depthsim::estimators::scoring
