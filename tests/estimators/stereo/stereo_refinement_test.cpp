// The sub-pixel step on the images under a brightness difference between the views (a gain
// ramp like vignetting, a constant gain and offset), and the forward left-right check of
// left_right_check.h on hand-made rows.

#include "estimators/stereo/left_right_check.h"
#include "estimators/stereo/refinement_fixed_point.h"
#include "estimators/stereo/stereo_matcher.h"
#include "estimators/stereo/subpixel_refinement.h"
#include "sim/simd.h"
#include "tests/support/stereo_pairs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace depthsim::testing {
namespace {

namespace st = estimators::stereo;

constexpr float kInf = std::numeric_limits<float>::infinity();

// A fronto-parallel plane at 9.3 px (an exact resampling, see stereo_pairs.h).
StereoPair plane() {
    PairSpec spec;
    spec.background = 9.3;
    return make_pair(spec);
}

// The mean |refined - truth| over the pixels the refinement reaches (x >= 11, rows and
// columns 3 px from the edges), starting from the rounded truth.
double mean_error(const StereoPair& p, const st::GreyImage& right, st::RefinementCost cost,
                  st::Subpixel fit) {
    std::vector<float> d(p.truth.size());
    for (std::size_t i = 0; i < d.size(); ++i) d[i] = std::round(p.truth[i]);
    st::refine_on_images(d, p.left, right, 5, cost, fit, sim::simd_level());
    double sum = 0.0;
    int n = 0;
    const int w = p.left.width, h = p.left.height;
    for (int y = 3; y < h - 3; ++y) {
        for (int x = 11; x < w - 3; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * w + x;
            sum += std::abs(d[i] - p.truth[i]);
            ++n;
        }
    }
    return sum / n;
}

// The right view darkened towards both edges by up to 8% (a vignetting-like gain 1 - 0.08 r^2,
// r = 1 at the edges): at a point's two image positions, 9.3 px apart, the gains differ by
// up to 0.16 * 9.3 / 80 ~ 1.9%, and by up to ~0.5% across a 5 px window.
st::GreyImage ramp(st::GreyImage image) {
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const double r = (x - 0.5 * image.width) / (0.5 * image.width);
            image.pixels[static_cast<std::size_t>(y) * image.width + x] *=
                static_cast<float>(1.0 - 0.08 * r * r);
        }
    }
    return image;
}

// The right view with a constant gain and offset.
st::GreyImage gain_offset(st::GreyImage image, double gain, double offset) {
    for (float& v : image.pixels) v = static_cast<float>(gain * v + offset);
    return image;
}

TEST(StereoRefinement, ZeroMeanCostsAreUnbiasedByAGainRamp) {
    const StereoPair p = plane();
    const st::GreyImage dark = gain_offset(ramp(p.right), 0.9, 0.0);
    const double zsad = mean_error(p, dark, st::RefinementCost::kZsad, st::Subpixel::kEquiangular);
    const double zncc = mean_error(p, dark, st::RefinementCost::kZncc, st::Subpixel::kParabola);
    const double sad = mean_error(p, dark, st::RefinementCost::kSad, st::Subpixel::kEquiangular);
    const double clean =
        mean_error(p, p.right, st::RefinementCost::kSad, st::Subpixel::kEquiangular);
    // With equal brightness the equiangular fit of the 5 x 5 SAD is within 0.06 px on this
    // texture (measured 0.051: the fit's residual, the texture being not piecewise linear).
    // A right view 10% darker and with the ramp must not add more than 0.03 px to that with
    // the zero-mean costs (measured +0.011 ZSAD, +0.020 ZNCC: what is left is the gain's
    // variation across the window, which a window mean cannot remove), while plain SAD is
    // pulled far off (measured 0.24 px: the brightness step of ~13 grey levels dominates
    // its V near the minimum).
    EXPECT_LT(clean, 0.06);
    EXPECT_LT(zsad, clean + 0.03) << "sad " << sad << " clean " << clean;
    EXPECT_LT(zncc, clean + 0.03) << "sad " << sad << " clean " << clean;
    EXPECT_GT(sad, zsad + 0.1) << "the brightness step should bias plain SAD; zsad " << zsad;
}

TEST(StereoRefinement, ZnccIsInvariantToGainAndOffset) {
    const StereoPair p = plane();
    std::vector<float> plain(p.truth.size()), scaled;
    for (std::size_t i = 0; i < plain.size(); ++i) plain[i] = std::round(p.truth[i]);
    scaled = plain;
    st::refine_on_images(plain, p.left, p.right, 5, st::RefinementCost::kZncc,
                         st::Subpixel::kParabola, sim::simd_level());
    st::refine_on_images(scaled, p.left, gain_offset(p.right, 0.7, 25.0), 5,
                         st::RefinementCost::kZncc, st::Subpixel::kParabola, sim::simd_level());
    // ZNCC(l, a r + b) = ZNCC(l, r) for a > 0; what remains is the rounding of a r + b to
    // float (~1e-5 grey levels relative), far below 1e-3 px.
    for (std::size_t i = 0; i < plain.size(); ++i) {
        ASSERT_NEAR(plain[i], scaled[i], 1e-3) << "pixel " << i;
    }
}

TEST(StereoRefinement, ZsadIsInvariantToAnOffset) {
    const StereoPair p = plane();
    std::vector<float> plain(p.truth.size()), shifted;
    for (std::size_t i = 0; i < plain.size(); ++i) plain[i] = std::round(p.truth[i]);
    shifted = plain;
    st::refine_on_images(plain, p.left, p.right, 5, st::RefinementCost::kZsad,
                         st::Subpixel::kEquiangular, sim::simd_level());
    st::refine_on_images(shifted, p.left, gain_offset(p.right, 1.0, -12.0), 5,
                         st::RefinementCost::kZsad, st::Subpixel::kEquiangular, sim::simd_level());
    // The window means absorb the offset exactly up to float rounding of the images.
    for (std::size_t i = 0; i < plain.size(); ++i) {
        ASSERT_NEAR(plain[i], shifted[i], 1e-3) << "pixel " << i;
    }
}

// The window costs of subpixel_refinement.h straight from their definitions, in double:
// rows clipped to the image, columns clamped, means over the same window.
double brute_cost(const st::GreyImage& l, const st::GreyImage& r, int x, int y, int shift,
                  int window, st::RefinementCost cost) {
    const int radius = window / 2, y0 = std::max(y - radius, 0),
              y1 = std::min(y + radius, l.height - 1);
    auto at = [](const st::GreyImage& im, int cx, int cy) {
        return static_cast<double>(im.at(std::clamp(cx, 0, im.width - 1), cy));
    };
    double ml = 0.0, mr = 0.0, n = 0.0;
    for (int j = y0; j <= y1; ++j) {
        for (int i = -radius; i <= radius; ++i) {
            ml += at(l, x + i, j);
            mr += at(r, x + i - shift, j);
            n += 1.0;
        }
    }
    ml /= n;
    mr /= n;
    const bool zero_mean = cost == st::RefinementCost::kZsad || cost == st::RefinementCost::kZncc;
    double sum = 0.0, ll = 0.0, rr = 0.0;
    for (int j = y0; j <= y1; ++j) {
        for (int i = -radius; i <= radius; ++i) {
            const double a = at(l, x + i, j) - (zero_mean ? ml : 0.0);
            const double b = at(r, x + i - shift, j) - (zero_mean ? mr : 0.0);
            switch (cost) {
                case st::RefinementCost::kSad:
                case st::RefinementCost::kZsad:
                    sum += std::abs(a - b);
                    break;
                case st::RefinementCost::kSsd:
                    sum += (a - b) * (a - b);
                    break;
                case st::RefinementCost::kZncc:
                    sum += a * b;
                    ll += a * a;
                    rr += b * b;
                    break;
            }
        }
    }
    if (cost == st::RefinementCost::kZncc)
        return ll * rr > 0.0 ? 1.0 - sum / std::sqrt(ll * rr) : 1.0;
    return sum;
}

// A pair with a plane at 9.3 px, noise, and integer winners off by up to one pixel, so the
// fit sees asymmetric costs; columns near both edges (clamped windows) included. Every fourth
// row starts from scattered disparities instead, -2.6 to 66.4 px: shifts that differ by more
// than 32 px within 32 columns (the AVX-512 loop's blocks go pixel by pixel there), and
// pixels not refined (k < 1, or x - k - 1 < 0).
struct RefinementCase {
    StereoPair pair;
    std::vector<float> start;
};

RefinementCase refinement_case(double gain) {
    RefinementCase c{plane(), {}};
    add_noise(c.pair.left, 2.0, 3);
    add_noise(c.pair.right, 2.0, 4);
    c.pair.right = gain_offset(c.pair.right, gain, 0.0);
    c.start.resize(c.pair.truth.size());
    const int w = c.pair.left.width;
    for (std::size_t i = 0; i < c.start.size(); ++i) {
        const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
        c.start[i] = y % 4 == 0 ? static_cast<float>((x * 37 + y * 11) % 70 - 3) + 0.4f
                                : std::round(c.pair.truth[i]) +
                                      static_cast<float>(static_cast<int>(i % 3) - 1);
    }
    c.start[5] = kInf;  // invalid pixels stay invalid
    return c;
}

// Every cost, on the fixed-point path (SAD, ZSAD on these 8-bit-range images) and the
// float path (SSD, ZNCC, and SAD/ZSAD on images beyond the fixed-point range), against the
// brute-force costs and the same fit, on odd windows of one and of two 16-column chunks.
TEST(StereoRefinement, MatchesTheBruteForceWindowCosts) {
    for (const double gain : {1.0, 9.0}) {  // 9: grey levels up to ~2100, the float path
        const RefinementCase c = refinement_case(gain);
        const st::GreyImage& l = c.pair.left;
        const st::GreyImage& r = c.pair.right;
        for (const st::RefinementCost cost :
             {st::RefinementCost::kSad, st::RefinementCost::kSsd, st::RefinementCost::kZsad,
              st::RefinementCost::kZncc}) {
            for (const int window : {5, 7, 13, 21}) {
                SCOPED_TRACE(st::to_string(cost) + " window " + std::to_string(window) + " gain " +
                             std::to_string(gain));
                const st::Subpixel fit =
                    cost == st::RefinementCost::kSsd || cost == st::RefinementCost::kZncc
                        ? st::Subpixel::kParabola
                        : st::Subpixel::kEquiangular;
                std::vector<float> d = c.start;
                st::refine_on_images(d, l, r, window, cost, fit, sim::simd_level());
                const bool fixed = gain == 1.0 && (cost == st::RefinementCost::kSad ||
                                                   cost == st::RefinementCost::kZsad);
                double worst = 0.0;
                for (int y = 0; y < l.height; y += 7) {
                    for (int x = 0; x < l.width; ++x) {
                        const std::size_t i = static_cast<std::size_t>(y) * l.width + x;
                        const float s = c.start[i];
                        if (!std::isfinite(s)) {
                            ASSERT_FALSE(std::isfinite(d[i]));
                            continue;
                        }
                        const int k = static_cast<int>(std::lround(s));
                        if (k < 1 || x - k - 1 < 0) {
                            ASSERT_EQ(d[i], s) << x << "," << y;
                            continue;
                        }
                        // Far from the minimum (the scattered rows) the three costs lie
                        // nearly on a line, and the fit's small denominator amplifies the
                        // fixed point's rounding without bound: those rows serve
                        // SameBitsOnEverySimdLevel (against the scalar loop).
                        if (fixed && y % 4 == 0) continue;
                        const double expected =
                            k + st::subpixel_offset(brute_cost(l, r, x, y, k - 1, window, cost),
                                                    brute_cost(l, r, x, y, k, window, cost),
                                                    brute_cost(l, r, x, y, k + 1, window, cost),
                                                    fit);
                        worst = std::max(worst, std::abs(d[i] - expected));
                    }
                }
                // The float path differs from double sums by float rounding only: up to 441
                // terms of up to ~4e6 (SSD at gain 9) carry a relative error ~441 x 2^-24,
                // which the fit's differences of near-equal costs amplify (measured <= 1.3e-4
                // px). The fixed-point path rounds values to 1/16 and the zero-mean offset to
                // a whole 1/16 grey level (measured <= 0.0062 px, SAD over 5 x 5; ZSAD 13 x 13
                // 0.0023 px).
                EXPECT_LT(worst, fixed ? 0.01 : 5e-4);
            }
        }
    }
}

// Every instruction-set level this CPU runs gives the bits of the scalar loop, on both paths
// (gain 1: SAD and ZSAD in fixed point; gain 9: all in float), with both fits (the AVX-512
// fixed-point loop fits 8 pixels at a time).
TEST(StereoRefinement, SameBitsOnEverySimdLevel) {
    for (const double gain : {1.0, 9.0}) {
        const RefinementCase c = refinement_case(gain);
        for (const st::RefinementCost cost :
             {st::RefinementCost::kSad, st::RefinementCost::kSsd, st::RefinementCost::kZsad,
              st::RefinementCost::kZncc}) {
            for (const st::Subpixel fit : {st::Subpixel::kEquiangular, st::Subpixel::kParabola}) {
                for (const int window : {1, 7, 13, 21}) {
                    std::vector<float> scalar = c.start;
                    st::refine_on_images(scalar, c.pair.left, c.pair.right, window, cost, fit,
                                         sim::SimdLevel::kScalar);
                    EXPECT_NE(scalar, c.start);
                    for (const sim::SimdLevel level : sim::supported_simd_levels()) {
                        std::vector<float> d = c.start;
                        st::refine_on_images(d, c.pair.left, c.pair.right, window, cost, fit,
                                             level);
                        EXPECT_EQ(std::memcmp(d.data(), scalar.data(), d.size() * sizeof(float)), 0)
                            << st::to_string(cost) << " fit " << st::to_string(fit) << " window "
                            << window << " level " << sim::to_string(level) << " gain " << gain;
                    }
                }
            }
        }
    }
}

// Grey levels in [0, 125) on the 1/32 grid: half of them ties of the rounding to sixteenths
// (to even), and a row that is not a whole number of 16-pixel blocks.
st::GreyImage fixed_point_image(int w, int h, int seed) {
    st::GreyImage im{w, h, std::vector<float>(static_cast<std::size_t>(w) * h)};
    for (std::size_t i = 0; i < im.pixels.size(); ++i) {
        im.pixels[i] = static_cast<float>((i * 7919 + seed * 104729) % 4000) / 32.0f;
    }
    return im;
}

// The fixed-point path's setup on every level (AVX-512: the range scan and the quantisation
// 16 pixels at a time): the same decision and range, the same quantised images and window
// sums as the scalar loops.
TEST(StereoRefinement, FixedPointSetupIsTheSameOnEveryLevel) {
    for (const int w : {37, 64}) {
        const st::GreyImage l = fixed_point_image(w, 9, 1), r = fixed_point_image(w, 9, 2);
        st::FixedPointRange scalar_range;
        ASSERT_TRUE(st::fixed_point_applies(l, r, scalar_range, sim::SimdLevel::kScalar));
        st::FixedPointScratch scalar;
        st::prepare_fixed_point(l, r, scalar_range, 7, true, st::Subpixel::kEquiangular, scalar,
                                sim::SimdLevel::kScalar);
        for (const sim::SimdLevel level : sim::supported_simd_levels()) {
            SCOPED_TRACE("width " + std::to_string(w) + " level " + sim::to_string(level));
            st::FixedPointRange range;
            ASSERT_TRUE(st::fixed_point_applies(l, r, range, level));
            EXPECT_EQ(range.minimum, scalar_range.minimum);
            EXPECT_EQ(range.maximum, scalar_range.maximum);
            st::FixedPointScratch s;
            const st::FixedPointPlan plan =
                st::prepare_fixed_point(l, r, range, 7, true, st::Subpixel::kEquiangular, s, level);
            EXPECT_EQ(plan.level, level);
            EXPECT_EQ(s.left, scalar.left);
            EXPECT_EQ(s.right, scalar.right);
            EXPECT_EQ(s.sum_left, scalar.sum_left);
            EXPECT_EQ(s.sum_right, scalar.sum_right);
        }
    }
}

// Images the fixed-point path refuses, on every level: a NaN or an infinity (in a whole
// 16-pixel block and in the tail), a grey level beyond kFixedPointLimit, a span beyond
// kFixedPointRange.
TEST(StereoRefinement, FixedPointRefusesTheSameImagesOnEveryLevel) {
    const st::GreyImage good = fixed_point_image(37, 3, 3);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (const auto& [index, value] :
         {std::pair{5, nan}, std::pair{36, nan}, std::pair{20, kInf}, std::pair{110, -kInf},
          std::pair{7, 2500.0f}, std::pair{9, -1100.0f}}) {
        st::GreyImage bad = good;
        bad.pixels[static_cast<std::size_t>(index)] = value;
        for (const sim::SimdLevel level : sim::supported_simd_levels()) {
            st::FixedPointRange range;
            EXPECT_TRUE(st::fixed_point_applies(good, good, range, level));
            EXPECT_FALSE(st::fixed_point_applies(good, bad, range, level))
                << "pixel " << index << " = " << value << " level " << sim::to_string(level);
            EXPECT_FALSE(st::fixed_point_applies(bad, good, range, level))
                << "pixel " << index << " = " << value << " level " << sim::to_string(level);
        }
    }
}

TEST(StereoForwardCheck, RightViewTakesTheLowestCostClaimant) {
    // One row of 8: left x = 6 (d = 2) and x = 5 (d = 1) both map to right x = 4; x = 6 costs
    // less, so right 4 takes d = 2. x = 3 (d = 0) maps to right 3. Nothing maps to the rest.
    const std::vector<int> winner = {-1, -1, -1, 0, -1, 1, 2, -1};
    const std::vector<double> cost = {0, 0, 0, 5, 0, 9, 4, 0};
    const std::vector<int> right = st::forward_right_view(winner, cost, 8, 1);
    EXPECT_EQ(right, (std::vector<int>{-1, -1, -1, 0, 2, -1, -1, -1}));
}

TEST(StereoForwardCheck, TiesGoToTheLargestX) {
    const std::vector<int> winner = {-1, -1, -1, -1, -1, 1, 2, -1};
    const std::vector<double> cost = {0, 0, 0, 0, 0, 4, 4, 0};
    EXPECT_EQ(st::forward_right_view(winner, cost, 8, 1)[4], 2);
}

TEST(StereoForwardCheck, RefusedOnlyWhenFloorAndCeilBothDisagree) {
    // Right row: d_R(2) = 5, d_R(3) = 3, the rest unclaimed.
    const std::vector<int> right = {-1, -1, 5, 3, -1, -1, -1, -1};
    std::vector<float> left(8, kInf);
    left[6] = 3.4f;  // floor 3 -> right 3 (d_R 3: agrees): kept
    left[5] = 2.6f;  // floor 2 -> right 3 (d_R 3: |3 - 2| = 1 <= 1 agrees): kept
    left[7] = 4.5f;  // floor 4 -> right 3 (|3 - 4| = 1, agrees): kept
    std::vector<float> strict = left;
    EXPECT_EQ(st::forward_left_right_check(strict, right, 8, 1, 1.0), 0);
    // x = 4, d = 2.0: right 2 holds 5 (|5 - 2| = 3 > 1) and ceil = floor: refused.
    left[4] = 2.0f;
    strict = left;
    EXPECT_EQ(st::forward_left_right_check(strict, right, 8, 1, 1.0), 1);
    EXPECT_FALSE(std::isfinite(strict[4]));
    EXPECT_EQ(strict[6], 3.4f);
    // A right pixel nobody claimed cannot refuse: x = 7, d = 1 maps to right 6.
    std::vector<float> unclaimed(8, kInf);
    unclaimed[7] = 1.0f;
    EXPECT_EQ(st::forward_left_right_check(unclaimed, right, 8, 1, 1.0), 0);
    // Tolerance 0: x = 5, d = 2.6 (floor 2 -> right 3 holds 3, ceil 3 -> right 2 holds 5):
    // both disagree, refused.
    std::vector<float> exact(8, kInf);
    exact[5] = 2.6f;
    EXPECT_EQ(st::forward_left_right_check(exact, right, 8, 1, 0.0), 1);
}

TEST(StereoOptions, RefinementAndCheckDefaults) {
    st::StereoOptions o;
    const st::StereoOptions sgm = st::resolve(o);
    EXPECT_EQ(*sgm.refine_window, st::kSgmRefineWindow);
    EXPECT_EQ(*sgm.refine_cost, st::RefinementCost::kZsad);
    EXPECT_EQ(*sgm.subpixel, st::Subpixel::kEquiangular);  // zsad is L1-like
    EXPECT_EQ(*sgm.lr_mode, st::LrMode::kForward);
    o.refine_cost = st::RefinementCost::kZncc;
    EXPECT_EQ(*st::resolve(o).subpixel, st::Subpixel::kParabola);  // zncc is L2-like
    o.fill = true;
    EXPECT_EQ(*st::resolve(o).lr_mode, st::LrMode::kDiagonal);
    o.lr_mode = st::LrMode::kForward;  // an explicit mode is kept
    EXPECT_EQ(*st::resolve(o).lr_mode, st::LrMode::kForward);
    st::StereoOptions bm;
    bm.method = st::StereoMethod::kBm;
    EXPECT_EQ(*st::resolve(bm).refine_window, 0);  // bm fits on its aggregated costs
}

}  // namespace
}  // namespace depthsim::testing
