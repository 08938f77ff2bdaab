#include "estimators/scoring/report_data.h"

#include "sim/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace depthsim::estimators::scoring {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(ErrorLimit, IsThe99thPercentileOfTheMagnitude) {
    // |e| = 0, 1, ..., 100 (signs alternate): position 0.99 * 100 = 99 is exactly 99.
    std::vector<float> errors;
    for (int i = 0; i <= 100; ++i) errors.push_back(i % 2 ? -static_cast<float>(i) : i);
    errors.push_back(kNaN);  // not evaluated: ignored
    EXPECT_DOUBLE_EQ(error_limit(errors), 99.0);
}

TEST(ErrorLimit, IsOneWithoutANonZeroError) {
    EXPECT_EQ(error_limit(std::vector<float>{kNaN, kNaN}), 1.0);
    EXPECT_EQ(error_limit(std::vector<float>{0.0f, 0.0f}), 1.0);
    EXPECT_EQ(error_limit(std::vector<float>{}), 1.0);
}

TEST(DistanceBins, HandComputedMaeBiasRmsePerBin) {
    // Ground truth 1..4 m in 3 bins of 1 m: [1, 2), [2, 3), [3, 4] (4 is in the last).
    const std::vector<float> gt = {1.0f, 1.5f, 2.0f, 2.5f, 4.0f, 3.0f, kInf, 1.2f};
    const std::vector<float> error = {0.5f, -0.25f, 1.0f, 1.0f, -2.0f, kNaN, 3.0f, 0.25f};
    const std::vector<DistanceBin> bins = distance_bins(gt, error, 3);
    ASSERT_EQ(bins.size(), 3u);
    EXPECT_EQ(bins[0].from, 1.0);
    EXPECT_EQ(bins[0].to, 2.0);
    EXPECT_EQ(bins[2].to, 4.0);
    // Bin 0: errors 0.5, -0.25, 0.25 (1.2 m): MAE 1/3, bias 0.5/3, RMSE sqrt(0.375/3).
    EXPECT_EQ(bins[0].pixels, 3);
    EXPECT_DOUBLE_EQ(bins[0].mae, 1.0 / 3.0);
    EXPECT_DOUBLE_EQ(bins[0].bias, 0.5 / 3.0);
    EXPECT_DOUBLE_EQ(bins[0].rmse, std::sqrt(0.375 / 3.0));
    EXPECT_EQ(bins[1].pixels, 2);  // 2.0 and 2.5, both +1
    EXPECT_DOUBLE_EQ(bins[1].mae, 1.0);
    EXPECT_DOUBLE_EQ(bins[1].bias, 1.0);
    // Bin 2: only 4 m (error -2); 3 m has no estimate, +inf is unknown.
    EXPECT_EQ(bins[2].pixels, 1);
    EXPECT_DOUBLE_EQ(bins[2].bias, -2.0);
    EXPECT_DOUBLE_EQ(bins[2].rmse, 2.0);
}

TEST(DistanceBins, EmptyBinsAreNaNAndNoDataGivesNoBins) {
    const std::vector<float> gt = {1.0f, 4.0f};
    const std::vector<float> error = {0.1f, 0.2f};
    const std::vector<DistanceBin> bins = distance_bins(gt, error, 3);
    ASSERT_EQ(bins.size(), 3u);
    EXPECT_EQ(bins[1].pixels, 0);
    EXPECT_TRUE(std::isnan(bins[1].mae));
    EXPECT_TRUE(distance_bins(std::vector<float>{kInf}, std::vector<float>{0.1f}, 3).empty());
    EXPECT_THROW(distance_bins(gt, std::vector<float>{0.1f}, 3), sim::InternalError);
}

TEST(DistanceBinsFromJson, ReadsTheScoreArrayWithNullAsNaN) {
    const nlohmann::json score = {{"error_vs_distance",
                                   {{{"from_m", 1.0},
                                     {"to_m", 2.0},
                                     {"pixels", 10},
                                     {"mae", 0.5},
                                     {"bias", -0.1},
                                     {"rmse", 0.6}},
                                    {{"from_m", 2.0},
                                     {"to_m", 3.0},
                                     {"pixels", 0},
                                     {"mae", nullptr},
                                     {"bias", nullptr},
                                     {"rmse", nullptr}},
                                    {{"from", 20.0},
                                     {"to", 30.0},
                                     {"from_px", 20.0},
                                     {"to_px", 30.0},
                                     {"pixels", 4},
                                     {"mae", 0.5},
                                     {"bias", 0.5},
                                     {"rmse", 0.5}}}}};
    const std::vector<DistanceBin> bins = distance_bins_from_json(score);
    ASSERT_EQ(bins.size(), 3u);
    EXPECT_EQ(bins[0].from, 1.0);
    EXPECT_EQ(bins[0].to, 2.0);
    EXPECT_EQ(bins[0].pixels, 10);
    EXPECT_EQ(bins[0].bias, -0.1);
    EXPECT_TRUE(std::isnan(bins[1].mae));
    EXPECT_EQ(bins[2].from, 20.0);  // disparity bins: "from"/"to" in px
    EXPECT_EQ(bins[2].to, 30.0);
    EXPECT_TRUE(distance_bins_from_json(nlohmann::json{{"masks", {}}}).empty());
    EXPECT_TRUE(distance_bins_from_json(nullptr).empty());
}

}  // namespace
}  // namespace depthsim::estimators::scoring
