#include "sim/preview.h"

#include "sim/colormap.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace depthsim::sim {
namespace {

using Rgb8 = std::array<std::uint8_t, 3>;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

Rgb8 pixel(const std::vector<std::uint8_t>& rgb, std::size_t i) {
    return {rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]};
}

TEST(Colormap, TurboEndpointsMatchPublishedTable) {
    EXPECT_EQ(turbo(0.0), (Rgb8{48, 18, 59}));
    EXPECT_EQ(turbo(1.0), (Rgb8{122, 4, 3}));
    EXPECT_EQ(turbo(127.0 / 255.0), (Rgb8{161, 253, 61}));
    EXPECT_EQ(turbo(128.0 / 255.0), (Rgb8{164, 252, 60}));
    EXPECT_EQ(turbo(-3.0), turbo(0.0));  // clamped
    EXPECT_EQ(turbo(7.0), turbo(1.0));
    EXPECT_EQ(turbo(std::nan("")), turbo(0.0));
}

TEST(Colormap, TurboMatchesOpenCvAtEveryTableEntry) {
    // OpenCV's COLORMAP_TURBO is built from the same published data (as floats).
    cv::Mat ramp(1, 256, CV_8UC1);
    for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
    cv::Mat bgr;
    cv::applyColorMap(ramp, bgr, cv::COLORMAP_TURBO);
    for (int i = 0; i < 256; ++i) {
        const cv::Vec3b c = bgr.at<cv::Vec3b>(0, i);
        EXPECT_EQ(turbo(i / 255.0), (Rgb8{c[2], c[1], c[0]})) << "entry " << i;
    }
}

TEST(Colormap, TurboInterpolatesBetweenNeighbouringEntries) {
    for (int i = 0; i < 255; ++i) {
        const Rgb8 a = turbo(i / 255.0);
        const Rgb8 b = turbo((i + 1) / 255.0);
        const Rgb8 mid = turbo((i + 0.5) / 255.0);
        for (int k = 0; k < 3; ++k) {
            EXPECT_GE(mid[k], std::min(a[k], b[k])) << i;
            EXPECT_LE(mid[k], std::max(a[k], b[k])) << i;
        }
    }
}

TEST(Colormap, DivergingEndsAndMiddleMatchMorelandTable) {
    EXPECT_EQ(diverging(-1.0), (Rgb8{59, 76, 192}));
    EXPECT_EQ(diverging(0.0), (Rgb8{221, 221, 221}));
    EXPECT_EQ(diverging(1.0), (Rgb8{180, 4, 38}));
    EXPECT_EQ(diverging(0.5), (Rgb8{244, 154, 123}));  // table entry 24 of 0..32
    EXPECT_EQ(diverging(-5.0), diverging(-1.0));
    EXPECT_EQ(diverging(5.0), diverging(1.0));
    EXPECT_EQ(diverging(std::nan("")), diverging(0.0));
}

TEST(Colormap, DivergingIsBlueBelowZeroAndRedAbove) {
    for (int i = 1; i <= 100; ++i) {
        const Rgb8 neg = diverging(-i / 100.0);
        const Rgb8 pos = diverging(i / 100.0);
        EXPECT_GT(neg[2], neg[0]) << -i / 100.0;
        EXPECT_GT(pos[0], pos[2]) << i / 100.0;
    }
}

TEST(Percentile, MatchesNumpyLinearInterpolation) {
    // numpy.percentile([3, 1, 2, 4], q) with its default method, finite values only.
    const std::vector<float> v = {3.0f, kNaN, 1.0f, kInf, 2.0f, 4.0f, -kInf};
    EXPECT_EQ(percentile(v, 0.0), 1.0);
    EXPECT_EQ(percentile(v, 0.5), 2.5);
    EXPECT_EQ(percentile(v, 1.0), 4.0);
    EXPECT_NEAR(percentile(v, 0.1), 1.3, 1e-12);  // position 0.3: rounding of 0.1 * 3 only
    EXPECT_TRUE(std::isnan(percentile(std::vector<float>{kNaN, kInf}, 0.5)));
}

TEST(Srgb, EncodesKnownValues) {
    EXPECT_EQ(srgb_encode8(0.0), 0);
    EXPECT_EQ(srgb_encode8(1.0), 255);
    EXPECT_EQ(srgb_encode8(0.5), 188);   // 187.516
    EXPECT_EQ(srgb_encode8(0.18), 118);  // 117.646, "middle grey"
    EXPECT_EQ(srgb_encode8(0.8), 231);   // 231.115
    EXPECT_EQ(srgb_encode8(-1.0), 0);    // clamped
    EXPECT_EQ(srgb_encode8(2.0), 255);
}

TEST(Srgb, LinearSegmentEndsAtThreshold) {
    const double threshold = 0.0031308;
    EXPECT_EQ(srgb_oetf(0.002), 12.92 * 0.002);
    EXPECT_EQ(srgb_oetf(threshold), 12.92 * threshold);  // the threshold is on the linear part
    const double above = std::nextafter(threshold, 1.0);
    EXPECT_EQ(srgb_oetf(above), 1.055 * std::pow(above, 1.0 / 2.4) - 0.055);
    // The published constants make the two pieces meet to within 3e-8 (not exactly).
    EXPECT_NEAR(srgb_oetf(above), srgb_oetf(threshold), 1e-7);
}

TEST(DepthPreview, RangeIsFirstAndNinetyNinthPercentileOfFiniteValues) {
    // A ramp 0..99 m in scrambled order plus pixels with no surface.
    std::vector<float> depth;
    for (int i = 0; i < 100; ++i) depth.push_back(static_cast<float>((i * 37) % 100));
    depth.push_back(kInf);
    depth.push_back(kNaN);
    float lo = 0.0f;
    float hi = 0.0f;
    const std::vector<std::uint8_t> rgb = depth_preview(depth, 17, 6, &lo, &hi);
    ASSERT_EQ(rgb.size(), 3u * 102u);
    // numpy.percentile(range(100), [1, 99]) = [0.99, 98.01]; stored once as float.
    EXPECT_FLOAT_EQ(lo, 0.99f);
    EXPECT_FLOAT_EQ(hi, 98.01f);
    for (std::size_t i = 0; i < 100; ++i) {
        const double t = std::clamp((depth[i] - 0.99) / (98.01 - 0.99), 0.0, 1.0);
        EXPECT_EQ(pixel(rgb, i), turbo(1.0 - t)) << "depth " << depth[i];
    }
    EXPECT_EQ(pixel(rgb, 0), turbo(1.0));         // depth[0] = 0 m, the nearest: red end
    EXPECT_EQ(pixel(rgb, 100), (Rgb8{0, 0, 0}));  // +inf: black
    EXPECT_EQ(pixel(rgb, 101), (Rgb8{0, 0, 0}));  // NaN: black
}

TEST(DepthPreview, NearIsRedEndAndFarIsBlueEnd) {
    std::vector<float> depth(100);
    for (int i = 0; i < 100; ++i) depth[i] = 1.0f + 0.1f * i;
    const std::vector<std::uint8_t> rgb = depth_preview(depth, 10, 10);
    EXPECT_EQ(pixel(rgb, 0), (Rgb8{122, 4, 3}));
    EXPECT_EQ(pixel(rgb, 99), (Rgb8{48, 18, 59}));
}

TEST(DepthPreview, ConstantDepthIsMidMapAndNothingFiniteIsBlack) {
    const std::vector<std::uint8_t> flat = depth_preview(std::vector<float>(6, 2.5f), 3, 2);
    EXPECT_EQ(pixel(flat, 5), turbo(0.5));
    float lo = 0.0f;
    float hi = 0.0f;
    const std::vector<std::uint8_t> none =
        depth_preview(std::vector<float>{kInf, kNaN, -kInf, kInf}, 2, 2, &lo, &hi);
    EXPECT_EQ(none, std::vector<std::uint8_t>(12, 0));
    EXPECT_TRUE(std::isnan(lo));
    EXPECT_TRUE(std::isnan(hi));
}

TEST(ImagePreview, NinetyNinthPercentileLuminanceMapsToPointEight) {
    // Grey ramp 0..99: luminance = value (the Rec. 709 weights sum to 1), p99 = 98.01.
    std::vector<float> grey(100);
    for (int i = 0; i < 100; ++i) grey[i] = static_cast<float>(i);
    const std::vector<std::uint8_t> rgb = image_preview(grey, grey, grey, 10, 10);
    for (int i = 0; i < 100; ++i) {
        const double v = std::min(1.0, i * 0.8 / 98.01);
        const double encoded = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
        const auto want = static_cast<std::uint8_t>(std::lround(255.0 * encoded));
        EXPECT_EQ(pixel(rgb, i), (Rgb8{want, want, want})) << "value " << i;
    }
}

TEST(ImagePreview, UsesRec709LuminanceAndScalesChannelsTogether) {
    // 100 pure-green pixels of 1.0 (luminance 0.7152) set the exposure; a red pixel keeps
    // its colour, scaled by the same factor 0.8 / 0.7152.
    std::vector<float> r(101, 0.0f), g(101, 1.0f), b(101, 0.0f);
    r[100] = 0.5f;
    g[100] = 0.0f;
    const std::vector<std::uint8_t> rgb = image_preview(r, g, b, 101, 1);
    EXPECT_EQ(pixel(rgb, 0), (Rgb8{0, 255, 0}));  // 1.1186 clamps to 1
    EXPECT_EQ(pixel(rgb, 100), (Rgb8{srgb_encode8(0.5 * 0.8 / 0.7152), 0, 0}));
}

TEST(ImagePreview, NonFiniteAndAllZeroAreBlack) {
    const std::vector<float> zero(4, 0.0f);
    EXPECT_EQ(image_preview(zero, zero, zero, 2, 2), std::vector<std::uint8_t>(12, 0));
    const std::vector<float> r = {1.0f, kNaN, 1.0f, 1.0f};
    const std::vector<float> g = {1.0f, 1.0f, kInf, 1.0f};
    const std::vector<std::uint8_t> rgb = image_preview(r, g, r, 2, 2);
    EXPECT_EQ(pixel(rgb, 1), (Rgb8{0, 0, 0}));
    EXPECT_EQ(pixel(rgb, 2), (Rgb8{0, 0, 0}));
    EXPECT_EQ(pixel(rgb, 0), (Rgb8{231, 231, 231}));  // white exposed to 0.8
}

TEST(ErrorPreview, MapsSignedErrorOverLimit) {
    const std::vector<float> error = {-0.5f, -0.1f, 0.0f, 0.05f, 0.1f, 3.0f, kNaN, kInf};
    const std::vector<std::uint8_t> rgb = error_preview(error, 4, 2, 0.1f);
    EXPECT_EQ(pixel(rgb, 0), diverging(-1.0));
    EXPECT_EQ(pixel(rgb, 1), diverging(-1.0));
    EXPECT_EQ(pixel(rgb, 2), diverging(0.0));
    EXPECT_EQ(pixel(rgb, 3), diverging(0.5));
    EXPECT_EQ(pixel(rgb, 4), diverging(1.0));
    EXPECT_EQ(pixel(rgb, 5), diverging(1.0));
    EXPECT_EQ(pixel(rgb, 6), (Rgb8{0, 0, 0}));
    EXPECT_EQ(pixel(rgb, 7), (Rgb8{0, 0, 0}));
}

}  // namespace
}  // namespace depthsim::sim
