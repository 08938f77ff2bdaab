#pragma once
// Scoring a prediction against ground truth, per region (mask), with the metrics of the
// field's references: Middlebury's evaldisp for disparity (bad-δ, invalid, total bad,
// average error, RMS, error quantiles), the monocular-depth set (MAE, RMSE, AbsRel, SqRel,
// RMSE(log), δ < 1.25^k) for depth and range, and ToF-specific counts (wrap-around,
// multipath bias, flying pixels). Every metric's exact definition is in score_metrics.h and
// docs/cli/score.md.

#include "estimators/scoring/score_map.h"
#include "estimators/scoring/score_masks.h"

#include <nlohmann/json.hpp>

#include <span>
#include <string>
#include <vector>

namespace depthsim::estimators::scoring {

struct ScoreOptions {
    MapKind kind = MapKind::kDepth;
    std::vector<double> bad_thresholds_px = {0.5, 1.0, 2.0, 4.0};  // disparity
    int border_px = 0;                                             // excluded on every side
    int max_disparity = 0;           // > 0: also score without the left max_disparity columns
    double ambiguity_range_m = 0.0;  // > 0: ToF wrap-around share
    std::vector<double> distance_bin_edges_m;  // empty: automatic
    // Added by score-core:
    /// Disparity: valid predictions are clipped to [0, clip_disparity_px] as evaldisp does
    /// (its maxdisp; MiddEval3 passes calib.txt's ndisp). 0: the SDK's default 99999.
    double clip_disparity_px = 0.0;
    /// Disparity: round valid predictions to whole pixels first (evaldisp's rounddisp).
    bool round_disparity = false;
    /// ToF: an |error| within this of a non-zero multiple of the ambiguity range is a
    /// wrap-around error; 0: 5 % of the ambiguity range.
    double wrap_tolerance_m = 0.0;
    /// Flying pixels: a depth edge is a 3 x 3 GT neighbourhood spanning more than this (m).
    double flying_edge_gap_m = 0.1;
    /// Flying pixels: an estimate at an edge farther than this from every GT value of its
    /// 3 x 3 neighbourhood (m).
    double flying_tolerance_m = 0.05;
    /// Automatic error-vs-distance bins: this many equal bins over the GT values scored.
    int distance_bins = 8;
};

struct ScoreResult {
    /// {"kind": "...", "pixels": N, "masks": {"all": {metric: value, ...}, "nonocc": {...}},
    ///  "error_vs_distance": [{"from_m", "to_m", "pixels", "mae", "bias", "rmse"}...], ...}
    /// Stable, documented metric names (e.g. "bad_1.0", "invalid", "total_bad", "avgerr",
    /// "rms", "A50", "mae_m", "rmse_m", "abs_rel", "delta_1.25", "completeness", "bias_m" ...).
    nlohmann::json json;
    std::vector<float> signed_error;  // pred - gt per pixel; NaN where not evaluated
    std::string csv_header, csv_row;  // one row for tables
};

/// Throws ConfigError naming pred.source when `pred` and `gt` differ in size.
void check_same_size(const ScoreMap& pred, const ScoreMap& gt);

/// Scores `pred` against `gt` (same size, both of options.kind) over "all" pixels (first) and
/// each of `masks`, each restricted to the pixels inside the border. Throws ConfigError naming
/// pred.source / the mask when sizes differ; a bad option is an InternalError (the CLI checks).
ScoreResult score(const ScoreMap& pred, const ScoreMap& gt, std::span<const ScoreMask> masks,
                  const ScoreOptions& options);  // "all" is always scored, first

/// The metric names of a region's block for `options`, in JSON/CSV order.
std::vector<std::string> metric_names(const ScoreOptions& options);

}  // namespace depthsim::estimators::scoring
