// Matching costs and aggregation on synthetic pairs with a known integer shift: each cost,
// aggregated, picks the true disparity; census bits and Birchfield-Tomasi on analytic inputs.

#include "estimators/stereo/aggregation.h"
#include "estimators/stereo/census.h"
#include "estimators/stereo/disparity_selection.h"
#include "estimators/stereo/matching_cost.h"
#include "sim/simd.h"
#include "tests/support/stereo_pairs.h"

#include <gtest/gtest.h>

#include <limits>

namespace depthsim::testing {
namespace {

namespace st = estimators::stereo;

constexpr int kDisparities = 24;

StereoPair shifted_plane() {
    PairSpec spec;
    spec.background = 11.0;
    return make_pair(spec);
}

std::vector<float> wta(const st::CostVolume& v) {
    return st::select_disparity(v, {st::Subpixel::kNone, 0.0}, sim::simd_level()).disparity;
}

// A window cost that works picks the true shift at nearly every interior pixel; 0.98 leaves
// room for a few ambiguous windows of the random texture (value noise has no repeats).
constexpr double kMinRecovered = 0.98;

TEST(StereoCost, SadRecoversIntegerShift) {
    const StereoPair p = shifted_plane();
    const auto d =
        wta(st::box_aggregate(st::absolute_difference(p.left, p.right, kDisparities, 255.0f), 5));
    EXPECT_GT(fraction_within(d, p, 0.0, 4), kMinRecovered);
}

TEST(StereoCost, BtRecoversIntegerShift) {
    const StereoPair p = shifted_plane();
    const auto d =
        wta(st::box_aggregate(st::birchfield_tomasi(p.left, p.right, kDisparities, 255.0f), 5));
    EXPECT_GT(fraction_within(d, p, 0.0, 4), kMinRecovered);
}

TEST(StereoCost, NccRecoversIntegerShiftUnderGainAndOffset) {
    StereoPair p = shifted_plane();
    // NCC is invariant to an affine change of the right image's grey levels; SAD is not.
    for (float& v : p.right.pixels) v = 0.6f * v + 30.0f;
    const auto d = wta(st::ncc_cost(p.left, p.right, kDisparities, 7));
    EXPECT_GT(fraction_within(d, p, 0.0, 4), kMinRecovered);
}

TEST(StereoCost, CensusRecoversIntegerShiftUnderMonotoneChange) {
    StereoPair p = shifted_plane();
    // Census depends only on the order of grey levels.
    for (float& v : p.right.pixels) v = 255.0f * std::pow(v / 255.0f, 0.5f);
    const auto d = wta(st::box_aggregate(
        st::to_float(st::census_cost(p.left, p.right, kDisparities, 7, 5, sim::simd_level())), 3));
    EXPECT_GT(fraction_within(d, p, 0.0, 4), kMinRecovered);
}

TEST(StereoCost, GaussianAggregationRecoversIntegerShift) {
    const StereoPair p = shifted_plane();
    const auto d = wta(st::gaussian_aggregate(
        st::absolute_difference(p.left, p.right, kDisparities, 255.0f), 7, 1.5));
    EXPECT_GT(fraction_within(d, p, 0.0, 4), kMinRecovered);
}

TEST(StereoCost, CensusBitsAreDarkerNeighbours) {
    // 3x3 image, centre 5: neighbours row-major 1 9 2 / 8 _ 3 / 7 4 6; darker: 1 2 3 4, i.e.
    // every other neighbour.
    const st::GreyImage image{3, 3, {1, 9, 2, 8, 5, 3, 7, 4, 6}};
    for (const sim::SimdLevel level : sim::supported_simd_levels()) {
        const auto bits = st::census_transform(image, 3, 3, level);
        // Bit order: first neighbour is the most significant of the 8 bits.
        EXPECT_EQ(bits[4], 0b10101010u) << sim::to_string(level);
    }
}

// Every SIMD level gives the same codes: windows of up to 32 neighbours and of more (two
// words joined), rows that are not a whole number of 16-pixel blocks, grey levels with ties
// and a NaN (never darker, never lighter), and an image narrower than the window.
TEST(StereoCost, CensusCodesAreTheSameOnEverySimdLevel) {
    for (const auto& [w, h] :
         {std::pair{37, 9}, std::pair{50, 7}, std::pair{16, 4}, std::pair{3, 2}}) {
        st::GreyImage image{w, h, std::vector<float>(static_cast<std::size_t>(w) * h)};
        for (std::size_t i = 0; i < image.pixels.size(); ++i) {
            image.pixels[i] = static_cast<float>((i * 7919) % 23) + (i % 5 == 0 ? 0.5f : 0.0f);
        }
        image.pixels[image.pixels.size() / 2] = std::numeric_limits<float>::quiet_NaN();
        for (const auto& [ww, wh] : {std::pair{3, 3}, std::pair{5, 5}, std::pair{9, 7},
                                     std::pair{11, 5}, std::pair{7, 9}}) {
            std::vector<std::uint64_t> reference;
            for (const sim::SimdLevel level : sim::supported_simd_levels()) {
                std::vector<std::uint64_t> codes;
                std::vector<float> padded;
                st::census_transform(image, ww, wh, codes, padded, level);
                if (reference.empty()) reference = codes;
                EXPECT_EQ(codes, reference) << w << "x" << h << " window " << ww << "x" << wh
                                            << " level " << sim::to_string(level);
            }
        }
    }
}

TEST(StereoCost, CensusHammingDistanceIsPopcount) {
    const st::GreyImage left{3, 1, {1, 5, 9}};
    const st::GreyImage right{3, 1, {9, 5, 1}};
    // 3x1 window at x = 1: left neighbours 1, 9 -> bits 10; right 9, 1 -> bits 01; distance 2.
    for (const sim::SimdLevel level : sim::supported_simd_levels()) {
        const st::CostVolume16 c = st::census_cost(left, right, 1, 3, 1, level);
        EXPECT_EQ(c.at(1, 0)[0], 2) << sim::to_string(level);
    }
}

TEST(StereoCost, BirchfieldTomasiIsZeroForHalfPixelShiftOfRamp) {
    // A linear ramp shifted by half a pixel: AD is half the slope everywhere, BT is 0 because
    // the interpolated intervals overlap (the point of the measure).
    const int w = 16;
    st::GreyImage left{w, 1, std::vector<float>(w)}, right = left;
    for (int x = 0; x < w; ++x) {
        left.pixels[x] = 10.0f * x;
        right.pixels[x] = 10.0f * (x + 0.5f);
    }
    const st::CostVolume bt = st::birchfield_tomasi(left, right, 2, 255.0f);
    const st::CostVolume ad = st::absolute_difference(left, right, 2, 255.0f);
    for (int x = 2; x < w - 2; ++x) {
        EXPECT_FLOAT_EQ(bt.at(x, 0)[0], 0.0f) << x;
        EXPECT_FLOAT_EQ(bt.at(x, 0)[1], 0.0f) << x;
        EXPECT_FLOAT_EQ(ad.at(x, 0)[0], 5.0f) << x;
    }
}

TEST(StereoCost, TruncationCapsTheCost) {
    const st::GreyImage left{2, 1, {0, 200}}, right{2, 1, {0, 0}};
    EXPECT_FLOAT_EQ(st::absolute_difference(left, right, 1, 40.0f).at(1, 0)[0], 40.0f);
    EXPECT_FLOAT_EQ(st::birchfield_tomasi(left, right, 1, 40.0f).at(1, 0)[0], 40.0f);
}

TEST(StereoCost, BoxAggregationIsTheClippedWindowMean) {
    st::CostVolume v(3, 1, 1);
    v.data = {3, 6, 9};
    const st::CostVolume b = st::box_aggregate(v, 3);
    EXPECT_FLOAT_EQ(b.data[0], 4.5f);  // (3 + 6) / 2: the window is clipped at the border
    EXPECT_FLOAT_EQ(b.data[1], 6.0f);
    EXPECT_FLOAT_EQ(b.data[2], 7.5f);
}

}  // namespace
}  // namespace depthsim::testing
