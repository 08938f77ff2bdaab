#include "estimators/scoring/report_images.h"

#include "sim/colormap.h"
#include "sim/error.h"
#include "sim/preview.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace depthsim::estimators::scoring {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(ValueColour, NearIsRedAndFarBlueForDepthAndDisparity) {
    // Depth 1 m (near) and 3 m (far) on [1, 3]; disparity 40 px (near) and 10 px (far) on [10, 40].
    EXPECT_EQ(value_colour(1.0f, MapKind::kDepth, 1.0, 3.0), sim::turbo(1.0));
    EXPECT_EQ(value_colour(3.0f, MapKind::kRange, 1.0, 3.0), sim::turbo(0.0));
    EXPECT_EQ(value_colour(40.0f, MapKind::kDisparity, 10.0, 40.0), sim::turbo(1.0));
    EXPECT_EQ(value_colour(10.0f, MapKind::kDisparity, 10.0, 40.0), sim::turbo(0.0));
    EXPECT_EQ(value_colour(2.0f, MapKind::kDepth, 1.0, 3.0), sim::turbo(0.5));
    EXPECT_EQ(value_colour(9.0f, MapKind::kDepth, 1.0, 3.0), sim::turbo(0.0));  // clamped
    EXPECT_EQ(value_colour(kNaN, MapKind::kDepth, 1.0, 3.0), (Rgb8{0, 0, 0}));
    EXPECT_EQ(value_colour(kInf, MapKind::kDisparity, 1.0, 3.0), (Rgb8{0, 0, 0}));
    EXPECT_EQ(value_colour(2.0f, MapKind::kDepth, 2.0, 2.0), sim::turbo(0.5));  // flat scale
}

TEST(ValueColour, DepthMatchesTheProjectsDepthPreview) {
    // sim::depth_preview colours over its own 1st..99th percentile; so does value_range.
    std::vector<float> depth;
    for (int i = 0; i < 200; ++i) depth.push_back(0.5f + 0.01f * i);
    depth.push_back(kInf);
    const auto [lo, hi] = value_range(depth);
    EXPECT_EQ(colour_map_values(depth, MapKind::kDepth, lo, hi),
              sim::depth_preview(depth, static_cast<int>(depth.size()), 1));
}

TEST(ColourStops, RunFromLoToHiAndAcrossTheDivergingMap) {
    const std::vector<Rgb8> depth = value_colour_stops(MapKind::kDepth, 5);
    ASSERT_EQ(depth.size(), 5u);
    EXPECT_EQ(depth.front(), sim::turbo(1.0));  // lo = near = red end
    EXPECT_EQ(depth.back(), sim::turbo(0.0));
    EXPECT_EQ(value_colour_stops(MapKind::kDisparity, 5).front(), sim::turbo(0.0));
    const std::vector<Rgb8> error = error_colour_stops(3);
    EXPECT_EQ(error[0], (Rgb8{59, 76, 192}));
    EXPECT_EQ(error[1], (Rgb8{221, 221, 221}));
    EXPECT_EQ(error[2], (Rgb8{180, 4, 38}));
}

TEST(InputImageRgb, GreyAndRgbAreSrgbEncodedAndClipped) {
    const std::vector<float> grey = {0.0f, 1.0f, 2.0f, 0.5f, kNaN};
    const std::vector<std::uint8_t> rgb = input_image_rgb(grey, 1);
    ASSERT_EQ(rgb.size(), 15u);
    EXPECT_EQ(rgb[0], 0);
    EXPECT_EQ(rgb[3], 255);
    EXPECT_EQ(rgb[6], 255);                     // clipped
    EXPECT_EQ(rgb[9], sim::srgb_encode8(0.5));  // 188
    EXPECT_EQ(rgb[10], rgb[9]);
    EXPECT_EQ(rgb[12], 0);  // non-finite: black
    const std::vector<float> colour = {1.0f, 0.0f, 0.5f};
    EXPECT_EQ(input_image_rgb(colour, 3),
              (std::vector<std::uint8_t>{255, 0, sim::srgb_encode8(0.5)}));
    EXPECT_THROW(input_image_rgb(colour, 2), sim::InternalError);
}

}  // namespace
}  // namespace depthsim::estimators::scoring
