// Optical-flow metrics (estimators/scoring/flow_metrics.h) against hand-computed values:
// a constant error gives its end-point error and the angle of its space-time vectors; the
// outlier shares at their thresholds (KITTI's 5 % rule included); missing predictions and
// unknown ground truth; regions.

#include "estimators/scoring/flow_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace depthsim::estimators::scoring {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(FlowMetrics, AConstantErrorGivesItsEndPointAndAngularError) {
    // Prediction (1, 0) against ground truth (0, 0): EPE 1; the angle between (1, 0, 1) and
    // (0, 0, 1) is 45 degrees.
    const std::vector<float> u(6, 1.0f), v(6, 0.0f), g(6, 0.0f);
    const FlowMetrics m = flow_metrics(u, v, g, g);
    EXPECT_EQ(m.pixels, 6u);
    EXPECT_DOUBLE_EQ(m.epe, 1.0);
    EXPECT_NEAR(m.angular_deg, 45.0, 1e-12);
    EXPECT_EQ(m.r1, 0.0);  // EPE > 1 is strict
    EXPECT_EQ(m.missing, 0.0);
    // A perfect prediction: all zero.
    const FlowMetrics exact = flow_metrics(g, g, g, g);
    EXPECT_EQ(exact.epe, 0.0);
    EXPECT_EQ(exact.angular_deg, 0.0);
}

TEST(FlowMetrics, OutlierSharesFollowTheirThresholds) {
    // Ground truth (100, 0) everywhere; errors along x of 0.5, 2, 4 and 6 px. R1: 3 of 4,
    // R3: 2 of 4; KITTI Fl needs > 3 px and > 5 px (5 % of 100): only the 6 px error.
    const std::vector<float> gu(4, 100.0f), gv(4, 0.0f), v(4, 0.0f);
    const std::vector<float> u = {100.5f, 102.0f, 104.0f, 106.0f};
    const FlowMetrics m = flow_metrics(u, v, gu, gv);
    EXPECT_DOUBLE_EQ(m.r1, 0.75);
    EXPECT_DOUBLE_EQ(m.r3, 0.5);
    EXPECT_DOUBLE_EQ(m.fl, 0.25);
    EXPECT_DOUBLE_EQ(m.epe, (0.5 + 2.0 + 4.0 + 6.0) / 4.0);
}

TEST(FlowMetrics, MissingPredictionsAreOutliersAndUnknownTruthIsSkipped) {
    const std::vector<float> u = {0.0f, kNaN, 0.0f, 0.0f};
    const std::vector<float> v = {0.0f, 0.0f, 0.0f, 0.0f};
    const std::vector<float> gu = {0.0f, 0.0f, kNaN, 0.0f};
    const std::vector<float> gv = {0.0f, 0.0f, 0.0f, 0.0f};
    const FlowMetrics m = flow_metrics(u, v, gu, gv);
    EXPECT_EQ(m.pixels, 3u);  // the unknown ground truth is not evaluated
    EXPECT_DOUBLE_EQ(m.missing, 1.0 / 3.0);
    EXPECT_DOUBLE_EQ(m.r1, 1.0 / 3.0);
    EXPECT_DOUBLE_EQ(m.fl, 1.0 / 3.0);
    EXPECT_EQ(m.epe, 0.0);  // over the two predicted pixels
    // A region keeps only its pixels.
    const std::vector<std::uint8_t> region = {1, 0, 0, 1};
    const FlowMetrics r = flow_metrics(u, v, gu, gv, region);
    EXPECT_EQ(r.pixels, 2u);
    EXPECT_EQ(r.missing, 0.0);
    // An empty region: nothing evaluated, all zero.
    const FlowMetrics none = flow_metrics(u, v, gu, gv, std::vector<std::uint8_t>(4, 0));
    EXPECT_EQ(none.pixels, 0u);
    EXPECT_EQ(none.r1, 0.0);
}

}  // namespace
}  // namespace depthsim::estimators::scoring
