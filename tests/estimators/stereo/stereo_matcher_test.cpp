// The whole pipeline on synthetic pairs: every method and cost recovers an integer shift;
// a fronto-parallel plane at a sub-pixel disparity is recovered to < 0.1 px (the issue's
// criterion); sub-pixel fits are exact on their model curves; bad options are refused.

#include "estimators/stereo/stereo_matcher.h"

#include "estimators/stereo/disparity_selection.h"
#include "sim/error.h"
#include "sim/simd.h"
#include "tests/support/stereo_pairs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace depthsim::testing {
namespace {

namespace st = estimators::stereo;
using ::testing::HasSubstr;

st::StereoOptions options(st::StereoMethod method, std::optional<st::MatchingCost> cost = {}) {
    st::StereoOptions o;
    o.method = method;
    o.cost = cost;
    o.max_disparity = 24;
    if (method == st::StereoMethod::kAsw) o.window = 11;  // small: ASW is O(window^2)
    return st::resolve(o);
}

struct MethodCase {
    st::StereoMethod method;
    st::MatchingCost cost;
};

class StereoMethods : public ::testing::TestWithParam<MethodCase> {};

TEST_P(StereoMethods, RecoverIntegerShift) {
    PairSpec spec;
    spec.background = 9.0;
    const StereoPair p = make_pair(spec);
    const st::StereoResult r =
        st::match_stereo(p.left, p.right, options(GetParam().method, GetParam().cost));
    // Within 0.5 px (the sub-pixel fit on an exact integer shift moves little) on 98% of the
    // interior: the LR check may remove a few pixels, the texture has no repeats.
    EXPECT_GT(fraction_within(r.disparity, p, 0.5, 6), 0.98);
}

INSTANTIATE_TEST_SUITE_P(
    All, StereoMethods,
    ::testing::Values(MethodCase{st::StereoMethod::kBm, st::MatchingCost::kSad},
                      MethodCase{st::StereoMethod::kBm, st::MatchingCost::kNcc},
                      MethodCase{st::StereoMethod::kBm, st::MatchingCost::kCensus},
                      MethodCase{st::StereoMethod::kAsw, st::MatchingCost::kAd},
                      MethodCase{st::StereoMethod::kAsw, st::MatchingCost::kBt},
                      MethodCase{st::StereoMethod::kSgm, st::MatchingCost::kCensus},
                      MethodCase{st::StereoMethod::kSgm, st::MatchingCost::kAd},
                      MethodCase{st::StereoMethod::kSgm, st::MatchingCost::kBt}),
    [](const auto& test_info) {
        return st::to_string(test_info.param.method) + "_" + st::to_string(test_info.param.cost);
    });

// A StereoMatcher keeps its buffers from call to call: every result must be the bits of a
// fresh match_stereo, through pairs of different sizes (buffers grown, then reused larger
// than needed) and with the check modes and filling that use the other buffers.
TEST(StereoMatcher, ReusedBuffersGiveTheBitsOfAFreshRun) {
    auto pair = [](int w, int h, double d, std::uint32_t seed) {
        PairSpec spec;
        spec.width = w;
        spec.height = h;
        spec.background = d;
        spec.foreground = d + 7.4;
        spec.box = {w / 3, h / 4, w * 2 / 3, h * 3 / 4};
        spec.seed = seed;
        StereoPair p = make_pair(spec);
        add_noise(p.left, 2.0, seed + 1);
        add_noise(p.right, 2.0, seed + 2);
        return p;
    };
    const StereoPair pairs[] = {pair(160, 120, 9.3, 3), pair(96, 64, 5.6, 5),
                                pair(200, 90, 11.2, 7), pair(160, 120, 9.3, 3)};
    for (const bool fill : {false, true}) {
        st::StereoOptions o;
        o.max_disparity = 40;
        o.fill = fill;
        o = st::resolve(o);
        st::StereoMatcher matcher(o);
        for (const StereoPair& p : pairs) {
            const st::StereoResult fresh = st::match_stereo(p.left, p.right, o);
            const st::StereoResult& reused = matcher.match(p.left, p.right);
            ASSERT_EQ(reused.width, fresh.width);
            ASSERT_EQ(reused.height, fresh.height);
            EXPECT_EQ(std::memcmp(reused.disparity.data(), fresh.disparity.data(),
                                  fresh.disparity.size() * sizeof(float)),
                      0)
                << p.left.width << "x" << p.left.height << " fill " << fill;
            EXPECT_EQ(std::memcmp(reused.confidence.data(), fresh.confidence.data(),
                                  fresh.confidence.size() * sizeof(float)),
                      0);
            EXPECT_EQ(reused.valid, fresh.valid);
            EXPECT_EQ(reused.lr_rejected, fresh.lr_rejected);
            EXPECT_EQ(reused.filled, fresh.filled);
            EXPECT_GT(fraction_within(reused.disparity, p, 1.0, 8),
                      0.8);  // and it is a real result
        }
    }
}

// The options that reach every kernel: census SGM (8 paths; 5 paths with the diagonal check
// and filling; the fit on the costs with uniqueness), AD SGM, census BM with the fit on the
// images (fixed point), SAD BM with uniqueness and the float fit on the images (ZNCC), ASW.
std::vector<st::StereoOptions> every_kernel_options() {
    std::vector<st::StereoOptions> out(7);
    out[1].paths = 5;
    out[1].fill = true;
    out[2].refine_window = 0;
    out[2].uniqueness = 0.05;
    out[3].cost = st::MatchingCost::kAd;
    out[4].method = st::StereoMethod::kBm;
    out[4].cost = st::MatchingCost::kCensus;
    out[4].refine_window = 9;
    out[5].method = st::StereoMethod::kBm;
    out[5].uniqueness = 0.1;
    out[5].refine_window = 7;
    out[5].refine_cost = st::RefinementCost::kZncc;
    out[6].method = st::StereoMethod::kAsw;
    out[6].window = 9;
    for (st::StereoOptions& o : out) o.max_disparity = 40;
    return out;
}

// match_stereo on every level this CPU runs gives the bits of the scalar level, for options
// that reach every kernel.
TEST(StereoMatcher, SameBitsOnEverySimdLevel) {
    PairSpec spec;
    spec.background = 6.3;
    spec.foreground = 17.6;
    StereoPair p = make_pair(spec);
    add_noise(p.left, 3.0, 1);
    add_noise(p.right, 3.0, 2);
    for (st::StereoOptions o : every_kernel_options()) {
        o.simd = sim::SimdLevel::kScalar;
        const st::StereoOptions scalar_options = st::resolve(o);
        const std::string what = st::to_json(scalar_options).dump();
        const st::StereoResult scalar = st::match_stereo(p.left, p.right, scalar_options);
        EXPECT_GT(fraction_within(scalar.disparity, p, 1.0, 8), 0.7) << what;  // a real result
        for (const sim::SimdLevel level : sim::supported_simd_levels()) {
            o.simd = level;
            const st::StereoResult r = st::match_stereo(p.left, p.right, st::resolve(o));
            EXPECT_EQ(std::memcmp(r.disparity.data(), scalar.disparity.data(),
                                  scalar.disparity.size() * sizeof(float)),
                      0)
                << what << " level " << sim::to_string(level);
            EXPECT_EQ(std::memcmp(r.confidence.data(), scalar.confidence.data(),
                                  scalar.confidence.size() * sizeof(float)),
                      0)
                << what << " level " << sim::to_string(level);
            EXPECT_EQ(r.valid, scalar.valid);
            EXPECT_EQ(r.lr_rejected, scalar.lr_rejected);
            EXPECT_EQ(r.filled, scalar.filled);
        }
    }
}

// Mean |error| over the interior of a plane at disparity `d`.
double plane_error(double d, const st::StereoOptions& o) {
    PairSpec spec;
    spec.background = d;
    const StereoPair p = make_pair(spec);
    const st::StereoResult r = st::match_stereo(p.left, p.right, o);
    double sum = 0.0;
    std::size_t n = 0;
    for (int y = 8; y < spec.height - 8; ++y) {
        for (int x = 8 + 24; x < spec.width - 8; ++x) {
            const float e = r.disparity[static_cast<std::size_t>(y) * spec.width + x];
            if (!std::isfinite(e)) continue;
            sum += std::abs(e - d);
            ++n;
        }
    }
    EXPECT_GT(n, 0.95 * (spec.height - 16) * (spec.width - 40)) << "too few valid pixels";
    return sum / static_cast<double>(n);
}

TEST(StereoSubpixel, SgmPlaneWithinATenthOfAPixel) {
    // Fractions 0.25 and 0.75 are the worst case of a parabola fit (0 and 0.5 are exact by
    // symmetry); the bound is 0.1 px.
    for (double d : {7.25, 7.5, 7.75, 12.1}) {
        EXPECT_LT(plane_error(d, options(st::StereoMethod::kSgm)), 0.1) << "d = " << d;
    }
}

TEST(StereoSubpixel, BmPlaneWithinATenthOfAPixel) {
    for (double d : {7.25, 7.75}) {
        EXPECT_LT(plane_error(d, options(st::StereoMethod::kBm)), 0.1) << "d = " << d;
    }
}

TEST(StereoSubpixel, NoRefinementIsOffByTheFraction) {
    // Without refinement a 7.25 px plane comes out at 7: mean error 0.25 px (within 0.05 px
    // for the pixels rounded to 8 by noise in the costs). Shows the refinement matters.
    st::StereoOptions o = options(st::StereoMethod::kSgm);
    o.subpixel = st::Subpixel::kNone;
    EXPECT_NEAR(plane_error(7.25, o), 0.25, 0.05);
}

TEST(StereoSubpixel, ParabolaIsExactOnQuadraticCosts) {
    st::CostVolume v(6, 1, 8);
    const double truth = 4.3;
    for (int d = 0; d < 8; ++d) v.at(5, 0)[d] = static_cast<float>((d - truth) * (d - truth) + 1.0);
    const auto m = st::select_disparity(v, {st::Subpixel::kParabola, 0.0}, sim::simd_level());
    EXPECT_NEAR(m.disparity[5], truth, 1e-5);  // float costs: rounding only
}

TEST(StereoSubpixel, EquiangularIsExactOnVShapedCosts) {
    st::CostVolume v(6, 1, 8);
    const double truth = 4.3;
    for (int d = 0; d < 8; ++d) v.at(5, 0)[d] = static_cast<float>(std::abs(d - truth) + 1.0);
    const auto m = st::select_disparity(v, {st::Subpixel::kEquiangular, 0.0}, sim::simd_level());
    EXPECT_NEAR(m.disparity[5], truth, 1e-5);  // float costs: rounding only
    const auto parabola =
        st::select_disparity(v, {st::Subpixel::kParabola, 0.0}, sim::simd_level());
    EXPECT_GT(std::abs(parabola.disparity[5] - truth), 0.05);  // the parabola's pixel locking
}

TEST(StereoSelection, NoDisparityBeyondTheImage) {
    // At x the match x - d must exist: column 2 can only get d <= 2 even if d = 5 is cheapest.
    st::CostVolume v(4, 1, 6, 10.0f);
    v.at(2, 0)[5] = 0.0f;
    v.at(2, 0)[1] = 5.0f;
    const auto m = st::select_disparity(v, {st::Subpixel::kNone, 0.0}, sim::simd_level());
    EXPECT_EQ(m.disparity[2], 1.0f);
}

TEST(StereoOptions, RefusesImpossibleCombinations) {
    st::StereoOptions o;
    o.method = st::StereoMethod::kAsw;
    o.cost = st::MatchingCost::kCensus;
    EXPECT_THAT([&] { st::resolve(o); }, ::testing::ThrowsMessage<sim::UsageError>(
                                             HasSubstr("--cost census: not a cost of method asw")));
    o = {};
    o.window = 9;
    EXPECT_THAT([&] { st::resolve(o); }, ::testing::ThrowsMessage<sim::UsageError>(
                                             HasSubstr("--window: does not apply to method sgm")));
    o = {};
    o.method = st::StereoMethod::kBm;
    o.window = 4;
    EXPECT_THAT([&] { st::resolve(o); }, ::testing::ThrowsMessage<sim::UsageError>(HasSubstr(
                                             "--window: must be odd in [1, 101], got 4")));
    o = {};
    o.census_width = 9;
    o.census_height = 9;
    EXPECT_THAT([&] { st::resolve(o); }, ::testing::ThrowsMessage<sim::UsageError>(
                                             HasSubstr("--census-window: must be WxH")));
    o = {};
    o.p1 = 10;
    o.p2 = 5;
    EXPECT_THAT([&] { st::resolve(o); }, ::testing::ThrowsMessage<sim::UsageError>(
                                             HasSubstr("--p1/--p2: must satisfy 0 <= P1 <= P2")));
    o = {};
    o.p2 = 9000;
    EXPECT_THAT([&] { st::resolve(o); },
                ::testing::ThrowsMessage<sim::UsageError>(HasSubstr("got P1 8 P2 9000")));
    o = {};
    o.uniqueness = 1.0;
    EXPECT_THAT([&] { st::resolve(o); }, ::testing::ThrowsMessage<sim::UsageError>(
                                             HasSubstr("--uniqueness: must be in [0, 1)")));
    o = {};
    o.lr_tolerance_px = -1.0;
    EXPECT_THAT([&] { st::resolve(o); }, ::testing::ThrowsMessage<sim::UsageError>(
                                             HasSubstr("--lr-tolerance: must be >= 0")));
    o = {};
    o.cost = st::MatchingCost::kBt;
    o.truncation = 0.0f;
    EXPECT_THAT([&] { st::resolve(o); }, ::testing::ThrowsMessage<sim::UsageError>(
                                             HasSubstr("--truncation: must be in (0, 4096]")));
}

// resolve() takes the level of DEPTHSIM_SIMD (sim::simd_level()) unless one is given, and
// keeps a given one; to_json leaves it out (every level gives the same bits), so the record
// of the options is the same on every machine.
TEST(StereoOptions, SimdLevelIsResolvedButNotRecorded) {
    st::StereoOptions o;
    EXPECT_EQ(st::resolve(o).simd, sim::simd_level());
    const std::string json = st::to_json(st::resolve(o)).dump();
    EXPECT_EQ(json.find("simd"), std::string::npos) << json;
    for (const sim::SimdLevel level : sim::supported_simd_levels()) {
        o.simd = level;
        EXPECT_EQ(st::resolve(o).simd, level);
        EXPECT_EQ(st::to_json(st::resolve(o)).dump(), json);
    }
}

}  // namespace
}  // namespace depthsim::testing
