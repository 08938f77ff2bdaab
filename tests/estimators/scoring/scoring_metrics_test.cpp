// Hand-computed cases for every scoring metric (estimators/scoring/score_metrics.h): small
// arrays whose answers are worked out in the comments, including invalid predictions,
// unknown ground truth, masks, and each rule of the Middlebury SDK's evaldisp.cpp.
// Tolerances: the metrics are double sums of a handful of float inputs; 1e-6 (relative to
// values of order 1..100) covers the float rounding of inputs such as 10.4f.

#include "estimators/scoring/score.h"
#include "estimators/scoring/score_metrics.h"
#include "sim/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace depthsim::estimators::scoring {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kTol = 1e-6;

ScoreMap map_of(int w, int h, std::vector<float> v, const char* source) {
    ScoreMap m;
    m.width = w;
    m.height = h;
    m.values = std::move(v);
    m.source = source;
    return m;
}

// GT  : 10 10 10 10 inf 10 10  5     (pixel 4 unknown)
// pred: 10.4 11.5 13 inf 3 25 -2 NaN  (pixels 3 and 7 have no estimate)
const ScoreMap kDispGt = map_of(8, 1, {10, 10, 10, 10, kInf, 10, 10, 5}, "gt");
const ScoreMap kDispPred = map_of(8, 1, {10.4f, 11.5f, 13, kInf, 3, 25, -2, kNaN}, "pred");

ScoreOptions disparity_options() {
    ScoreOptions o;
    o.kind = MapKind::kDisparity;
    return o;
}

TEST(ScoreDisparity, MiddleburyMetricsByHand) {
    ScoreOptions o = disparity_options();
    o.clip_disparity_px = 20;  // 25 -> 20 (evaldisp's maxdisp)
    const nlohmann::json all = score(kDispPred, kDispGt, {}, o).json["masks"]["all"];
    // n = 7 (pixel 4 skipped), invalid = 2 (inf, NaN); valid |e| = 0.4, 1.5, 3, 10 (20 - 10),
    // 10 (-2 clipped to 0).
    EXPECT_EQ(all["pixels"], 7);
    EXPECT_EQ(all["valid_pixels"], 5);
    EXPECT_NEAR(all["bad_0.5"].get<double>(), 100.0 * 4 / 7, kTol);
    EXPECT_NEAR(all["bad_1.0"].get<double>(), 100.0 * 4 / 7, kTol);
    EXPECT_NEAR(all["bad_2.0"].get<double>(), 100.0 * 3 / 7, kTol);
    EXPECT_NEAR(all["bad_4.0"].get<double>(), 100.0 * 2 / 7, kTol);
    EXPECT_NEAR(all["invalid"].get<double>(), 100.0 * 2 / 7, kTol);
    EXPECT_NEAR(all["total_bad"].get<double>(), 100.0 * 5 / 7, kTol);  // bad_2.0 + invalid
    EXPECT_NEAR(all["total_bad_0.5"].get<double>(), 100.0 * 6 / 7, kTol);
    EXPECT_NEAR(all["avgerr"].get<double>(), 24.9 / 5, kTol);  // over valid pixels only
    EXPECT_NEAR(all["rms"].get<double>(), std::sqrt(211.41 / 5), kTol);
    EXPECT_NEAR(all["bias_px"].get<double>(), 4.9 / 5, kTol);
    EXPECT_NEAR(all["completeness"].get<double>(), 100.0 * 5 / 7, kTol);
    // Sorted |e| = 0.4 1.5 3 10 10: nearest rank ceil(0.5 * 5) = 3rd, ceil(0.9 * 5) = 5th.
    EXPECT_NEAR(all["A50"].get<double>(), 3.0, kTol);
    EXPECT_NEAR(all["A90"].get<double>(), 10.0, kTol);
    EXPECT_NEAR(all["A99"].get<double>(), 10.0, kTol);
}

TEST(ScoreDisparity, ClipsToZeroAndToTheSdkDefaultRange) {
    // Without a range evaldisp clips to [0, 99999]: 25 stays (e = 15), -2 still becomes 0.
    const nlohmann::json all =
        score(kDispPred, kDispGt, {}, disparity_options()).json["masks"]["all"];
    EXPECT_NEAR(all["avgerr"].get<double>(), (0.4 + 1.5 + 3 + 15 + 10) / 5, kTol);
    EXPECT_NEAR(all["bias_px"].get<double>(), (0.4 + 1.5 + 3 + 15 - 10) / 5, kTol);
    EXPECT_EQ(scored_prediction(1e6, disparity_options()), 99999.0);
}

TEST(ScoreDisparity, RoundsLikeRounddisp) {
    ScoreOptions o = disparity_options();
    o.round_disparity = true;
    o.clip_disparity_px = 20;
    // 10.4 -> 10 (e 0), 11.5 -> 12 (e 2), 13, 20, 0: |e| = 0 2 3 10 10.
    const nlohmann::json all = score(kDispPred, kDispGt, {}, o).json["masks"]["all"];
    EXPECT_NEAR(all["avgerr"].get<double>(), 25.0 / 5, kTol);
    EXPECT_NEAR(all["bad_0.5"].get<double>(), 100.0 * 4 / 7, kTol);
    EXPECT_NEAR(all["bad_2.0"].get<double>(), 100.0 * 3 / 7, kTol);  // 2 is not > 2
}

TEST(ScoreDisparity, OnlyMaskPixelsAreEvaluated) {
    ScoreOptions o = disparity_options();
    o.clip_disparity_px = 20;
    // The mask keeps pixels 1, 2, 3, 6, 7: n = 5, invalid 2 (3, 7), |e| = 1.5, 3, 10.
    const ScoreMask mask{"m", {0, 1, 1, 1, 1, 0, 1, 1}};
    const nlohmann::json j = score(kDispPred, kDispGt, std::span(&mask, 1), o).json;
    const nlohmann::json& m = j["masks"]["m"];
    EXPECT_EQ(m["pixels"], 5);  // pixel 4 is in the mask but its GT is unknown
    EXPECT_NEAR(m["bad_1.0"].get<double>(), 60.0, kTol);
    EXPECT_NEAR(m["invalid"].get<double>(), 40.0, kTol);
    EXPECT_NEAR(m["total_bad"].get<double>(), 80.0, kTol);  // bad_2.0 (3, 10) + invalid
    EXPECT_NEAR(m["avgerr"].get<double>(), 14.5 / 3, kTol);
    EXPECT_EQ(j["mask_order"], nlohmann::json({"all", "m"}));
    EXPECT_EQ(j["masks"]["all"]["pixels"], 7);  // "all" is always scored too
}

TEST(ScoreDisparity, EmptyRegionGivesNulls) {
    const ScoreMask none{"none", std::vector<std::uint8_t>(8, 0)};
    const ScoreResult r = score(kDispPred, kDispGt, std::span(&none, 1), disparity_options());
    EXPECT_EQ(r.json["masks"]["none"]["pixels"], 0);
    EXPECT_TRUE(r.json["masks"]["none"]["bad_1.0"].is_null());
    EXPECT_TRUE(r.json["masks"]["none"]["avgerr"].is_null());
}

TEST(ScoreDisparity, SignedErrorIsNaNWhereNotEvaluated) {
    ScoreOptions o = disparity_options();
    o.clip_disparity_px = 20;
    const ScoreResult r = score(kDispPred, kDispGt, {}, o);
    ASSERT_EQ(r.signed_error.size(), 8u);
    EXPECT_NEAR(r.signed_error[0], 0.4, 1e-5);  // float(10.4) - 10
    EXPECT_NEAR(r.signed_error[5], 10.0, kTol);
    EXPECT_NEAR(r.signed_error[6], -10.0, kTol);
    for (int i : {3, 4, 7}) EXPECT_TRUE(std::isnan(r.signed_error[i])) << i;
}

TEST(ScoreDisparity, BorderAndLeftStrip) {
    // 4 x 3, GT 5 everywhere; the prediction is 1 px off in column 0 and 3 px off in column 1.
    std::vector<float> p(12, 5.0f);
    for (int y = 0; y < 3; ++y) {
        p[y * 4] = 6.0f;
        p[y * 4 + 1] = 8.0f;
    }
    const ScoreMap pred = map_of(4, 3, p, "pred"),
                   gt = map_of(4, 3, std::vector<float>(12, 5), "gt");
    ScoreOptions o = disparity_options();
    o.max_disparity = 2;
    ScoreResult r = score(pred, gt, {}, o);
    EXPECT_NEAR(r.json["masks"]["all"]["avgerr"].get<double>(), (3 * 1 + 3 * 3) / 12.0, kTol);
    EXPECT_EQ(r.json["without_left_strip"]["columns"], 2);
    EXPECT_EQ(r.json["without_left_strip"]["masks"]["all"]["pixels"], 6);
    EXPECT_NEAR(r.json["without_left_strip"]["masks"]["all"]["avgerr"].get<double>(), 0.0, kTol);
    o.max_disparity = 0;
    o.border_px = 1;  // only pixels (1, 1) and (2, 1) remain: errors 3 and 0
    r = score(pred, gt, {}, o);
    EXPECT_EQ(r.json["masks"]["all"]["pixels"], 2);
    EXPECT_NEAR(r.json["masks"]["all"]["avgerr"].get<double>(), 1.5, kTol);
    EXPECT_FALSE(r.json.contains("without_left_strip"));
}

TEST(ScoreDisparity, CsvHasOneColumnPerMetricAndMask) {
    const ScoreMask mask{"m", {0, 1, 1, 1, 1, 0, 1, 1}};
    const ScoreResult r = score(kDispPred, kDispGt, std::span(&mask, 1), disparity_options());
    const auto count = [](const std::string& s) { return std::count(s.begin(), s.end(), ','); };
    EXPECT_EQ(count(r.csv_header), count(r.csv_row));
    EXPECT_EQ(count(r.csv_header),
              2 + 2 * static_cast<long>(metric_names(disparity_options()).size()));
    EXPECT_NE(r.csv_header.find(",all.bad_2.0,"), std::string::npos);
    EXPECT_NE(r.csv_header.find(",m.avgerr,"), std::string::npos);
    EXPECT_EQ(r.csv_row.rfind("pred,gt,disparity,7,5,", 0), 0u) << r.csv_row;
}

TEST(ScoreDisparity, RejectsMismatchedSizesAndMasks) {
    const ScoreMap small = map_of(4, 1, {1, 2, 3, 4}, "small.pfm");
    try {
        score(small, kDispGt, {}, disparity_options());
        FAIL() << "no error";
    } catch (const sim::ConfigError& e) {
        EXPECT_STREQ(e.what(),
                     "small.pfm: prediction is 4 x 1, expected the ground truth's 8 x 1 (gt)");
    }
    const ScoreMask wrong{"m", {1, 1}};
    EXPECT_THROW(score(kDispPred, kDispGt, std::span(&wrong, 1), disparity_options()),
                 sim::ConfigError);
}

// GT 1 2 4 inf 2, pred 1.1 1.5 4 3 NaN: n = 4, valid (1.1, 1), (1.5, 2), (4, 4).
TEST(ScoreDepth, MetricsByHand) {
    const ScoreMap gt = map_of(5, 1, {1, 2, 4, kInf, 2}, "gt");
    const ScoreMap pred = map_of(5, 1, {1.1f, 1.5f, 4, 3, kNaN}, "pred");
    const nlohmann::json all = score(pred, gt, {}, ScoreOptions{}).json["masks"]["all"];
    EXPECT_EQ(all["pixels"], 4);
    EXPECT_NEAR(all["invalid"].get<double>(), 25.0, kTol);
    EXPECT_NEAR(all["completeness"].get<double>(), 75.0, kTol);
    EXPECT_NEAR(all["mae_m"].get<double>(), 0.6 / 3, kTol);
    EXPECT_NEAR(all["rmse_m"].get<double>(), std::sqrt(0.26 / 3), kTol);
    EXPECT_NEAR(all["abs_rel"].get<double>(), (0.1 + 0.25) / 3, kTol);
    EXPECT_NEAR(all["sq_rel_m"].get<double>(), (0.01 + 0.125) / 3, kTol);
    // ln 1.1 = 0.0953102, ln 0.75 = -0.2876821: sqrt((0.0090840 + 0.0827610) / 3) = 0.1749714.
    EXPECT_NEAR(all["rmse_log"].get<double>(), 0.1749714, 1e-6);
    // max ratios 1.1, 1.333, 1: two of three below 1.25, all below 1.5625.
    EXPECT_NEAR(all["delta_1.25"].get<double>(), 200.0 / 3, kTol);
    EXPECT_NEAR(all["delta_1.25^2"].get<double>(), 100.0, kTol);
    EXPECT_NEAR(all["delta_1.25^3"].get<double>(), 100.0, kTol);
    EXPECT_NEAR(all["bias_m"].get<double>(), -0.4 / 3, kTol);
    EXPECT_NEAR(all["A50_m"].get<double>(), 0.1, kTol);  // sorted 0 0.1 0.5: 2nd
    EXPECT_FALSE(all.contains("wrap_around"));           // no ambiguity range given
}

TEST(ScoreDepth, NonPositiveValuesAreUnknownOrInvalid) {
    const ScoreMap gt = map_of(3, 1, {0, 2, 2}, "gt");
    const ScoreMap pred = map_of(3, 1, {1, -1, 2}, "pred");
    const nlohmann::json all = score(pred, gt, {}, ScoreOptions{}).json["masks"]["all"];
    EXPECT_EQ(all["pixels"], 2);        // GT 0 is unknown
    EXPECT_EQ(all["valid_pixels"], 1);  // a depth of -1 is no estimate
}

TEST(ScoreTof, WrapAroundShare) {
    // R = 2 m, tolerance 5 % = 0.1 m; e = +2.02 (k 1), -2.0 (k 1), 0.5 (k 0), +4.05 (k 2).
    const ScoreMap gt = map_of(4, 1, {3, 3, 3, 3}, "gt");
    const ScoreMap pred = map_of(4, 1, {5.02f, 1.0f, 3.5f, 7.05f}, "pred");
    ScoreOptions o;
    o.kind = MapKind::kRange;
    o.ambiguity_range_m = 2.0;
    ScoreResult r = score(pred, gt, {}, o);
    EXPECT_NEAR(r.json["masks"]["all"]["wrap_around"].get<double>(), 75.0, kTol);
    EXPECT_EQ(r.json["tof"]["wrap_tolerance_m"], 0.1);
    o.wrap_tolerance_m = 0.03;  // 4.05 is now 0.05 from 4
    r = score(pred, gt, {}, o);
    EXPECT_NEAR(r.json["masks"]["all"]["wrap_around"].get<double>(), 50.0, kTol);
}

TEST(ScoreTof, MultipathBiasIsTheBiasOverTheMpiMask) {
    const ScoreMap gt = map_of(4, 1, {2, 2, 2, 2}, "gt");
    const ScoreMap pred = map_of(4, 1, {2.0f, 2.0f, 2.25f, 2.75f}, "pred");
    const ScoreMask mpi{"mpi", {0, 0, 1, 1}};
    ScoreOptions o;
    o.kind = MapKind::kRange;
    const ScoreResult r = score(pred, gt, std::span(&mpi, 1), o);
    EXPECT_NEAR(r.json["tof"]["multipath_bias_m"].get<double>(), 0.5, kTol);
    EXPECT_EQ(r.json["tof"]["multipath_pixels"], 2);
    EXPECT_NEAR(r.json["masks"]["all"]["bias_m"].get<double>(), 0.25, kTol);
}

TEST(ScoreTof, FlyingPixelsAtADepthEdge) {
    // 4 x 3: columns 0-1 at 1 m, 2-3 at 3 m. Edge pixels (3 x 3 GT spread > 0.1 m): columns
    // 1 and 2, 6 pixels. (1, 1) estimates 2 m, 1 m from both sides: flying. (2, 1) estimates
    // 3.02 m, 0.02 m from its own side: not flying.
    std::vector<float> g = {1, 1, 3, 3, 1, 1, 3, 3, 1, 1, 3, 3};
    std::vector<float> p = g;
    p[5] = 2.0f;
    p[6] = 3.02f;
    const ScoreResult r = score(map_of(4, 3, p, "pred"), map_of(4, 3, g, "gt"), {}, ScoreOptions{});
    EXPECT_EQ(r.json["masks"]["all"]["edge_pixels"], 6);
    EXPECT_NEAR(r.json["masks"]["all"]["flying_pixels"].get<double>(), 100.0 / 6, kTol);
}

TEST(ScoreDistance, ErrorVsDistanceBins) {
    // GT 1 2 3 4, errors +0.1 -0.1 +0.3 +0.5, bins [1, 2.5) [2.5, 4].
    const ScoreMap gt = map_of(4, 1, {1, 2, 3, 4}, "gt");
    const ScoreMap pred = map_of(4, 1, {1.1f, 1.9f, 3.3f, 4.5f}, "pred");
    ScoreOptions o;
    o.distance_bin_edges_m = {1.0, 2.5, 4.0};
    const nlohmann::json bins = score(pred, gt, {}, o).json["error_vs_distance"];
    ASSERT_EQ(bins.size(), 2u);
    EXPECT_EQ(bins[0]["from_m"], 1.0);
    EXPECT_EQ(bins[0]["to_m"], 2.5);
    EXPECT_EQ(bins[0]["pixels"], 2);
    EXPECT_NEAR(bins[0]["mae"].get<double>(), 0.1, 1e-6);
    EXPECT_NEAR(bins[0]["bias"].get<double>(), 0.0, 1e-6);
    EXPECT_EQ(bins[1]["pixels"], 2);  // 4 is the last bin's closed upper edge
    EXPECT_NEAR(bins[1]["bias"].get<double>(), 0.4, 1e-6);
    EXPECT_NEAR(bins[1]["rmse"].get<double>(), std::sqrt((0.09 + 0.25) / 2), 1e-6);
    // Automatic: 8 equal bins from the smallest to the largest GT value.
    const nlohmann::json automatic = score(pred, gt, {}, ScoreOptions{}).json["error_vs_distance"];
    ASSERT_EQ(automatic.size(), 8u);
    EXPECT_EQ(automatic[0]["from_m"], 1.0);
    EXPECT_EQ(automatic[7]["to_m"], 4.0);
}

TEST(ScoreQuantile, NearestRank) {
    const std::vector<double> v = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
    EXPECT_EQ(nearest_rank(v, 0.5), 5);
    EXPECT_EQ(nearest_rank(v, 0.9),
              9);  // ceil(0.9 * 10) = 9, guarded against q * n rounding above 9
    EXPECT_EQ(nearest_rank(v, 0.95), 10);
    EXPECT_EQ(nearest_rank({7.0}, 0.01), 7);
    EXPECT_TRUE(std::isnan(nearest_rank({}, 0.5)));
}

TEST(ScoreKeys, BadKeys) {
    EXPECT_EQ(bad_key(0.5), "bad_0.5");
    EXPECT_EQ(bad_key(1.0), "bad_1.0");
    EXPECT_EQ(bad_key(4.0), "bad_4.0");
    EXPECT_EQ(bad_key(0.25), "bad_0.25");
}

}  // namespace
}  // namespace depthsim::estimators::scoring
