#pragma once
// The metrics of one scored region, computed from its samples. Definitions (n = evaluated
// pixels: in the region and with known ground truth; V = the valid ones among them, i.e.
// with an estimate; e_i = p_i - g_i over V; shares are percentages of n unless stated):
//
// Disparity (Middlebury SDK evaldisp.cpp, 2015 version, which this follows rule by rule):
//   a valid prediction is clipped to [0, maxdisp] (and optionally rounded) before e_i;
//   bad_δ = 100 |{i ∈ V : |e_i| > δ}| / n;  invalid = 100 (n - |V|) / n;
//   total_bad_δ = bad_δ + invalid (evaldisp's "totbad"); "total_bad" is total_bad_2.0
//   (MiddEval3's default threshold) when 2 px is a threshold, else that of the first;
//   avgerr = Σ_V |e_i| / |V|;  rms = sqrt(Σ_V e_i² / |V|);  A_q = the nearest-rank q-quantile
//   of |e_i| over V (the ceil(q |V|)-th smallest).
// Depth / range (Eigen et al. 2014's set, over V): mae = mean |e|, rmse = sqrt(mean e²),
//   abs_rel = mean |e| / g, sq_rel = mean e² / g, rmse_log = sqrt(mean (ln p - ln g)²),
//   delta_1.25^k = 100 |{max(p/g, g/p) < 1.25^k}| / |V|, bias = mean e, A_q as above (m).
// Every kind: completeness = 100 |V| / n.
// Flying pixels (depth, range): an edge pixel is a valid pixel whose 3 x 3 neighbourhood's
//   known GT values span more than flying_edge_gap_m; it is flying when its estimate is
//   farther than flying_tolerance_m from every one of them; flying_pixels = 100 flying / edge.
// Wrap-around (ambiguity range R > 0): 100 |{i ∈ V : k = round(|e_i| / R) >= 1 and
//   ||e_i| - k R| <= tolerance}| / |V|.

#include "estimators/scoring/score.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace depthsim::estimators::scoring {

/// The pixels of one region: every evaluated pixel, and the prediction (after the disparity
/// clipping) and ground truth of the valid ones, in pixel order.
struct RegionSamples {
    std::size_t evaluated = 0;
    std::size_t invalid = 0;
    std::vector<double> pred;
    std::vector<double> gt;
    std::vector<std::size_t> index;  // pixel index of each valid sample
};

/// Whether a ground-truth value of `kind` is known: finite, and > 0 for depth and range.
bool gt_known(MapKind kind, float g);
/// Whether a prediction of `kind` is an estimate: finite, and > 0 for depth and range.
bool pred_valid(MapKind kind, float p);
/// The prediction as scored: disparities clipped to [0, maxdisp] and optionally rounded
/// (evaldisp), other kinds unchanged.
double scored_prediction(double p, const ScoreOptions& options);

/// Collects the samples of the pixels where `include` is 1.
RegionSamples collect(const ScoreMap& pred, const ScoreMap& gt,
                      const std::vector<std::uint8_t>& include, const ScoreOptions& options);

/// The nearest-rank quantile of `values` (sorted ascending): the ceil(q n)-th smallest,
/// q in (0, 1]; NaN when empty.
double nearest_rank(const std::vector<double>& sorted, double q);

/// The metric block of a region (values null when no pixel is evaluated or valid).
nlohmann::json region_metrics(const RegionSamples& s, const ScoreMap& gt,
                              const ScoreOptions& options);

/// The JSON key of a bad-pixel threshold: "bad_0.5", "bad_1.0", "bad_0.25".
std::string bad_key(double threshold_px);

}  // namespace depthsim::estimators::scoring
