// The line-buffered SIMD SGM (sgm_sweeps.h) against a brute-force evaluation of the path
// recursion on a tiny volume, against the reference sgm_aggregate on random volumes for every
// SIMD level this CPU runs, and for thread-count invariance. All comparisons are exact: the
// arithmetic is integer.

#include "estimators/stereo/census.h"
#include "estimators/stereo/left_right_check.h"
#include "estimators/stereo/sgm.h"
#include "estimators/stereo/sgm_line_buffers.h"
#include "estimators/stereo/sgm_single_pass.h"
#include "estimators/stereo/sgm_sweeps.h"
#include "estimators/stereo/stereo_matcher.h"
#include "sim/simd.h"
#include "tests/support/stereo_pairs.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <tuple>

namespace depthsim::testing {
namespace {

namespace st = estimators::stereo;

st::CostVolume16 random_volume(int w, int h, int nd, int max_cost, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> cost(0, max_cost);
    st::CostVolume16 v(w, h, nd);
    for (auto& c : v.data) c = static_cast<std::uint16_t>(cost(rng));
    return v;
}

// Grey levels with integer and fractional values (the P2 of integer and fractional steps).
st::GreyImage random_image(int w, int h, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> grey(0.0f, 255.0f);
    st::GreyImage im{w, h, std::vector<float>(static_cast<std::size_t>(w) * h)};
    for (std::size_t i = 0; i < im.pixels.size(); ++i) {
        im.pixels[i] = i % 3 == 0 ? grey(rng) : std::floor(grey(rng));
    }
    return im;
}

// The 8 directions r (predecessor p - r), and the 5 of the single pass (along the row both
// ways, and from the row above).
const std::vector<std::array<int, 2>> kAllPaths = {{1, 0}, {-1, 0}, {0, 1},  {0, -1},
                                                   {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
const std::vector<std::array<int, 2>> kSinglePassPaths = {{1, 0}, {-1, 0}, {0, 1}, {1, 1}, {-1, 1}};

// sum_r L_r(p, d) straight from sgm.h's formula, one direction at a time, pixels in an
// order that visits p - r before p.
std::vector<int> brute_force(const st::CostVolume16& c, const st::GreyImage& im,
                             const st::SgmParams& prm,
                             const std::vector<std::array<int, 2>>& dirs = kAllPaths) {
    const int w = c.width, h = c.height, nd = c.disparities;
    std::vector<int> sum(c.data.size(), 0);
    for (const auto& r : dirs) {
        std::vector<int> l(c.data.size(), 0);
        for (int iy = 0; iy < h; ++iy) {
            const int y = r[1] >= 0 ? iy : h - 1 - iy;
            for (int ix = 0; ix < w; ++ix) {
                const int x = r[0] >= 0 ? ix : w - 1 - ix;
                const int qx = x - r[0], qy = y - r[1];
                const std::size_t p = (static_cast<std::size_t>(y) * w + x) * nd;
                if (qx < 0 || qx >= w || qy < 0 || qy >= h) {
                    for (int d = 0; d < nd; ++d) l[p + d] = c.data[p + d];
                } else {
                    const std::size_t q = (static_cast<std::size_t>(qy) * w + qx) * nd;
                    const int qmin = *std::min_element(l.begin() + q, l.begin() + q + nd);
                    int p2 = prm.p2;
                    if (prm.p2_gradient > 0.0) {
                        const double g = prm.p2_gradient;
                        const double step = std::abs(im.at(x, y) - im.at(qx, qy));
                        p2 = std::max(prm.p1,
                                      static_cast<int>(std::nearbyint(prm.p2 * g / (g + step))));
                    }
                    for (int d = 0; d < nd; ++d) {
                        int m = std::min(l[q + d], qmin + p2);
                        if (d > 0) m = std::min(m, l[q + d - 1] + prm.p1);
                        if (d + 1 < nd) m = std::min(m, l[q + d + 1] + prm.p1);
                        l[p + d] = c.data[p + d] + m - qmin;
                    }
                }
            }
        }
        for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += l[i];
    }
    return sum;
}

std::vector<int> as_int(const st::CostVolume16& v) { return {v.data.begin(), v.data.end()}; }

// Every pair of a value of `values` and a level this CPU runs.
std::vector<std::pair<int, sim::SimdLevel>> every_level_with(std::initializer_list<int> values) {
    std::vector<std::pair<int, sim::SimdLevel>> out;
    for (const int v : values) {
        for (const sim::SimdLevel level : sim::supported_simd_levels()) out.emplace_back(v, level);
    }
    return out;
}

TEST(SgmFast, MatchesBruteForceOnATinyVolume) {
    const st::CostVolume16 c = random_volume(7, 5, 6, 40, 1);
    const st::GreyImage im = random_image(7, 5, 2);
    for (const st::SgmParams prm : {st::SgmParams{5, 30, 0.0}, st::SgmParams{5, 30, 10.0}}) {
        const std::vector<int> truth = brute_force(c, im, prm);
        EXPECT_EQ(as_int(st::sgm_aggregate(c, im, prm)), truth);
        for (const sim::SimdLevel level : sim::supported_simd_levels()) {
            EXPECT_EQ(as_int(st::sgm_aggregate_fast(c, im, prm, level)), truth)
                << "level " << sim::to_string(level) << " p2_gradient " << prm.p2_gradient;
        }
    }
}

// Random volumes with D below, at and above one 32-lane block and costs up to the largest
// C_max + P2 allowed (the 16-bit sum then uses its whole range), each with a grey image of
// fractional levels and one of whole levels (8-bit images).
struct RandomCase {
    int w, h, nd, max_cost;
    st::SgmParams prm;
};
const RandomCase kRandomCases[] = {{23, 11, 1, 62, {8, 96, 10.0}},
                                   {31, 17, 13, 62, {8, 96, 10.0}},
                                   {40, 9, 32, 62, {8, 96, 0.0}},
                                   {19, 21, 45, 7000, {300, 1191, 25.0}},
                                   {33, 8, 64, 62, {0, 0, 0.0}}};

// Calls check(case, costs, image, description) for every case and both kinds of image.
template <typename Check>
void for_random_cases(std::uint32_t seed, const Check& check) {
    for (const bool integer : {false, true}) {
        for (const RandomCase& k : kRandomCases) {
            const st::CostVolume16 c = random_volume(k.w, k.h, k.nd, k.max_cost, ++seed);
            st::GreyImage im = random_image(k.w, k.h, ++seed);
            if (integer) {
                for (float& v : im.pixels) v = std::floor(v);
            }
            check(k, c, im,
                  std::to_string(k.w) + "x" + std::to_string(k.h) + " D " + std::to_string(k.nd) +
                      (integer ? " integer" : " fractional"));
        }
    }
}

TEST(SgmFast, SameBitsAsTheReferenceOnRandomVolumes) {
    for_random_cases(10, [](const RandomCase& k, const st::CostVolume16& c, const st::GreyImage& im,
                            const std::string& what) {
        const st::CostVolume16 ref = st::sgm_aggregate(c, im, k.prm);
        for (const sim::SimdLevel level : sim::supported_simd_levels()) {
            EXPECT_EQ(st::sgm_aggregate_fast(c, im, k.prm, level).data, ref.data)
                << what << " level " << sim::to_string(level);
        }
    });
}

// The 5-path single pass against the brute force of its 5 directions, on every SIMD level:
// on the tiny volume of MatchesBruteForceOnATinyVolume and on the random cases.
TEST(SgmSinglePass, MatchesBruteForceOfItsFivePaths) {
    const st::CostVolume16 tiny = random_volume(7, 5, 6, 40, 1);
    const st::GreyImage tiny_image = random_image(7, 5, 2);
    auto check = [](const RandomCase& k, const st::CostVolume16& c, const st::GreyImage& im,
                    const std::string& what) {
        const std::vector<int> truth = brute_force(c, im, k.prm, kSinglePassPaths);
        for (const sim::SimdLevel level : sim::supported_simd_levels()) {
            EXPECT_EQ(as_int(st::sgm_aggregate_single_pass(c, im, k.prm, level)), truth)
                << what << " level " << sim::to_string(level);
        }
    };
    for (const st::SgmParams prm : {st::SgmParams{5, 30, 0.0}, st::SgmParams{5, 30, 10.0}}) {
        check({7, 5, 6, 40, prm}, tiny, tiny_image, "tiny");
    }
    for_random_cases(50, check);
}

// Rows [y0, y1) of a volume or an image.
st::CostVolume16 rows_of(const st::CostVolume16& v, int y0, int y1) {
    st::CostVolume16 out(v.width, y1 - y0, v.disparities);
    std::copy(v.at(0, y0), v.at(0, y0) + out.data.size(), out.data.begin());
    return out;
}
st::GreyImage rows_of(const st::GreyImage& im, int y0, int y1) {
    const auto first = im.pixels.begin() + static_cast<std::ptrdiff_t>(y0) * im.width;
    return {im.width, y1 - y0,
            std::vector<float>(first, first + static_cast<std::ptrdiff_t>(y1 - y0) * im.width)};
}

// The stripes tile the image in order; all but the first warm up over `warmup_rows` rows
// above them (fewer where the image ends); their work (own rows, plus half a row per warm-up
// row) differs by at most a row; an image shorter than a stripe has one.
TEST(SgmSinglePass, StripesTileTheImageWithEqualWork) {
    for (const auto& [height, layout, count] :
         {std::tuple{480, st::SgmStripeLayout{}, 2}, std::tuple{720, st::SgmStripeLayout{}, 3},
          std::tuple{1080, st::SgmStripeLayout{}, 5}, std::tuple{100, st::SgmStripeLayout{}, 1},
          std::tuple{48, st::SgmStripeLayout{12, 5}, 4},
          std::tuple{21, st::SgmStripeLayout{7, 9}, 3},
          std::tuple{480, st::SgmStripeLayout{0, 32}, 1}}) {
        const std::vector<st::SgmStripe> stripes = st::sgm_stripes(height, layout);
        ASSERT_EQ(static_cast<int>(stripes.size()), count) << height;
        double lo = 1e9, hi = 0;
        for (std::size_t k = 0; k < stripes.size(); ++k) {
            const st::SgmStripe& s = stripes[k];
            EXPECT_EQ(s.begin, k == 0 ? 0 : stripes[k - 1].end) << height << " stripe " << k;
            EXPECT_LT(s.begin, s.end);
            EXPECT_EQ(s.warmup, k == 0 ? 0 : std::max(0, s.begin - layout.warmup_rows));
            const double work = (s.end - s.begin) + 0.5 * (s.begin - s.warmup);
            lo = std::min(lo, work);
            hi = std::max(hi, work);
        }
        EXPECT_EQ(stripes.back().end, height);
        EXPECT_LE(hi - lo, 1.0) << height;
    }
}

// Each stripe of the single pass is the brute force of the 5 paths on its own rows, from its
// warm-up row down, kept from its first row: so S near a stripe's top is that of paths from
// above that start at the warm-up row.
TEST(SgmSinglePass, EachStripeIsTheBruteForceOfItsRows) {
    const st::SgmStripeLayout layout{4, 3};
    for_random_cases(90, [&](const RandomCase& k, const st::CostVolume16& c,
                             const st::GreyImage& im, const std::string& what) {
        const std::vector<st::SgmStripe> stripes = st::sgm_stripes(k.h, layout);
        ASSERT_GT(stripes.size(), 1u) << what;
        std::vector<int> truth;
        for (const st::SgmStripe& s : stripes) {
            const std::vector<int> part = brute_force(
                rows_of(c, s.warmup, s.end), rows_of(im, s.warmup, s.end), k.prm, kSinglePassPaths);
            const std::size_t skip = static_cast<std::size_t>(s.begin - s.warmup) * k.w * k.nd;
            truth.insert(truth.end(), part.begin() + static_cast<std::ptrdiff_t>(skip), part.end());
        }
        for (const sim::SimdLevel level : sim::supported_simd_levels()) {
            EXPECT_EQ(as_int(st::sgm_aggregate_single_pass(c, im, k.prm, level, layout)), truth)
                << what << " level " << sim::to_string(level);
        }
        // The stripes change S (where a path carries anything from row to row: not with one
        // disparity or zero penalties, where L = C).
        if (k.nd > 1 && k.prm.p2 > 0) {
            EXPECT_NE(
                as_int(st::sgm_aggregate_single_pass(c, im, k.prm, sim::simd_level(), {0, 0})),
                truth)
                << what;
        }
    });
}

// Both schedules, the single pass with one stripe and with 4 (12 rows, 5 rows of warm-up),
// on 1, 2 and 3 threads.
TEST(SgmFast, BothSchedulesGiveTheSameBitsOnAnyThreadCount) {
    const st::CostVolume16 c = random_volume(64, 48, 32, 62, 5);
    const st::GreyImage im = random_image(64, 48, 6);
    const st::SgmParams prm{8, 96, 10.0};
    using Aggregate = std::function<st::CostVolume16()>;
    const Aggregate schedules[] = {
        [&] { return st::sgm_aggregate_fast(c, im, prm, sim::simd_level()); },
        [&] {
            return st::sgm_aggregate_single_pass(c, im, prm, sim::simd_level(), {0, 0});
        },
        [&] {
            return st::sgm_aggregate_single_pass(c, im, prm, sim::simd_level(), {12, 5});
        }};
    for (const Aggregate& aggregate : schedules) {
        auto run = [&](int threads) {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
            return aggregate().data;
        };
        const std::vector<std::uint16_t> one = run(1);
        EXPECT_EQ(run(2), one);
        EXPECT_EQ(run(3), one);
    }
}

// The P2 planes of the adaptive penalty on every level (AVX-512: 8 steps at a time in
// double) against Penalty, the scalar form, at every step between neighbours: rows that are
// not a whole number of 8 steps, integer and fractional grey levels, a NaN (P2 = P1 both
// ways) and a step far beyond 255; and the same planes, margins included, as the scalar level.
TEST(SgmFast, PenaltyPlanesAreTheSameOnEveryLevel) {
    st::GreyImage im = random_image(29, 7, 61);
    im.pixels[40] = std::numeric_limits<float>::quiet_NaN();
    im.pixels[75] = 5000.0f;
    for (const st::SgmParams prm :
         {st::SgmParams{8, 96, 10.0}, st::SgmParams{300, 1191, 25.0}, st::SgmParams{8, 96, 0.0}}) {
        const st::Penalty penalty(prm);
        st::PenaltyPlanes scalar;
        scalar.compute(prm, im, sim::SimdLevel::kScalar);
        for (const sim::SimdLevel level : sim::supported_simd_levels()) {
            SCOPED_TRACE("P2 gradient " + std::to_string(prm.p2_gradient) + " level " +
                         sim::to_string(level));
            st::PenaltyPlanes planes;
            planes.compute(prm, im, level);
            int mismatches = 0;
            auto expect = [&](const std::vector<std::int16_t>& plane, int x, int y, int qx,
                              int qy) {
                if (qx < 0 || qx >= im.width || qy < 0) return;  // from outside: not used
                mismatches += *planes.at(plane, x, y) != penalty(im.at(x, y), im.at(qx, qy));
            };
            for (int y = 0; y < im.height; ++y) {
                for (int x = 0; x < im.width; ++x) {
                    expect(planes.left, x, y, x - 1, y);
                    expect(planes.up, x, y, x, y - 1);
                    expect(planes.up_left, x, y, x - 1, y - 1);
                    expect(planes.up_right, x, y, x + 1, y - 1);
                }
            }
            EXPECT_EQ(mismatches, 0);
            EXPECT_EQ(planes.left, scalar.left);
            EXPECT_EQ(planes.up, scalar.up);
            EXPECT_EQ(planes.up_left, scalar.up_left);
            EXPECT_EQ(planes.up_right, scalar.up_right);
        }
    }
}

TEST(SgmFast, RefusesPenaltiesThatCouldOverflow) {
    const st::CostVolume16 c = random_volume(4, 4, 4, 62, 7);
    const st::GreyImage im = random_image(4, 4, 8);
    EXPECT_THROW(st::sgm_aggregate_fast(c, im, {8, 8191, 0.0}, sim::simd_level()), std::exception);
    EXPECT_THROW(st::sgm_aggregate_fast(c, im, {9, 8, 0.0}, sim::simd_level()), std::exception);
}

// The Hamming costs on every level (AVX-512 VPOPCNTQ, POPCNT, bit slicing) against
// std::popcount of the census codes, with D below, at and above the 8- and 32-lane blocks,
// not a multiple of either, and the columns x < d that use the right image's first column.
TEST(SgmFast, CensusCostsArePopcountsOfTheCodesOnEveryLevel) {
    const st::GreyImage l = random_image(80, 6, 21), r = random_image(80, 6, 22);
    const std::vector<std::uint64_t> cl = st::census_transform(l, 9, 7, sim::SimdLevel::kScalar),
                                     cr = st::census_transform(r, 9, 7, sim::SimdLevel::kScalar);
    for (const sim::SimdLevel level : sim::supported_simd_levels()) {
        for (const int nd : {5, 21, 32, 45, 64, 100}) {
            const st::CostVolume16 c = st::census_cost(l, r, nd, 9, 7, level);
            int mismatches = 0;
            for (int y = 0; y < l.height; ++y) {
                for (int x = 0; x < l.width; ++x) {
                    const std::size_t i = static_cast<std::size_t>(y) * l.width;
                    for (int d = 0; d < nd; ++d) {
                        mismatches +=
                            c.at(x, y)[d] != std::popcount(cl[i + x] ^ cr[i + std::max(x - d, 0)]);
                    }
                }
            }
            EXPECT_EQ(mismatches, 0) << "D " << nd << " level " << sim::to_string(level);
        }
    }
}

// The right view's disparity against its definition: for right pixel x, the first d
// minimising S(x + d, d) over x + d inside the image (no sub-pixel fit, integer results).
TEST(SgmFast, RightViewIsTheDiagonalMinimum) {
    const st::CostVolume16 v = random_volume(37, 3, 12, 9, 31);  // few values: many ties
    const std::vector<float> right = st::right_view_disparity(v, st::Subpixel::kNone);
    for (int y = 0; y < v.height; ++y) {
        for (int x = 0; x < v.width; ++x) {
            int best = 0;
            for (int d = 1; d < std::min(v.disparities, v.width - x); ++d) {
                if (v.at(x + d, y)[d] < v.at(x + best, y)[best]) best = d;
            }
            EXPECT_EQ(right[static_cast<std::size_t>(y) * v.width + x], static_cast<float>(best))
                << x << "," << y;
        }
    }
}

// The left view's winner and peak-ratio confidence against their definitions (the integer
// winner: no sub-pixel fit), with many ties and D over one 32-lane block, on every level.
TEST(SgmFast, SelectionIsTheFirstMinimum) {
    for (const auto& [nd, level] : every_level_with({45, 64, 100, 128, 150})) {
        SCOPED_TRACE("D " + std::to_string(nd) + " level " + sim::to_string(level));
        const st::CostVolume16 v = random_volume(170, 3, nd, 6, 41);
        const st::DisparityMap map = st::select_disparity(v, {st::Subpixel::kNone, 0.0}, level);
        for (int y = 0; y < v.height; ++y) {
            for (int x = 0; x < v.width; ++x) {
                const std::uint16_t* c = v.at(x, y);
                const int n = std::min(v.disparities, x + 1);
                int best = 0;
                for (int d = 1; d < n; ++d) best = c[d] < c[best] ? d : best;
                int second = -1;
                for (int d = 0; d < n; ++d) {
                    if (std::abs(d - best) > 1 && (second < 0 || c[d] < second)) second = c[d];
                }
                const float conf =
                    second > 0 ? static_cast<float>(1.0 - static_cast<double>(c[best]) / second)
                               : 0.0f;
                const std::size_t i = static_cast<std::size_t>(y) * v.width + x;
                EXPECT_EQ(map.disparity[i], static_cast<float>(best)) << x << "," << y;
                EXPECT_EQ(map.confidence[i], conf) << x << "," << y;
            }
        }
    }
}

// select_row on integer costs on every level (AVX-512: 32 pixels at a time, the confidence,
// uniqueness and fit in vectors; from D = 32768, pixel by pixel with the AVX-512 winner
// searches for n <= 64, <= 128 and any n) gives the same bits as the scalar loop on the same
// costs in float, by-products included: every fit, with and without the uniqueness test, D
// from 1 to 150 and 32768, a row that is not a whole number of 32-pixel blocks, costs with
// many ties and with few.
TEST(SgmFast, IntegerSelectionMatchesTheScalarOneOnEveryLevel) {
    // Not [nd, level]: clang 14 (the sanitizer builds) cannot capture a structured binding.
    for (const auto& entry : every_level_with({1, 2, 45, 64, 100, 128, 150, 32768})) {
        const int nd = entry.first;
        const sim::SimdLevel level = entry.second;
        for (const int max_cost : {6, 4000}) {
            const st::CostVolume16 v = random_volume(170, 1, nd, max_cost, 43 + nd);
            const std::vector<float> f(v.data.begin(), v.data.end());
            for (const st::Subpixel fit :
                 {st::Subpixel::kNone, st::Subpixel::kParabola, st::Subpixel::kEquiangular}) {
                for (const double uniqueness : {0.0, 0.1}) {
                    SCOPED_TRACE("D " + std::to_string(nd) + " max " + std::to_string(max_cost) +
                                 " fit " + st::to_string(fit) + " uniqueness " +
                                 std::to_string(uniqueness) + " level " + sim::to_string(level));
                    struct Out {
                        std::vector<float> d, conf;
                        std::vector<int> winner;
                        std::vector<double> cost;
                    };
                    auto run = [&](const auto* row, sim::SimdLevel at) {
                        Out o{std::vector<float>(170), std::vector<float>(170),
                              std::vector<int>(170), std::vector<double>(170)};
                        st::select_row(row, static_cast<std::size_t>(nd), 170, nd,
                                       {fit, uniqueness}, at, o.d.data(), o.conf.data(),
                                       st::WinnerRow{o.winner.data(), o.cost.data()});
                        return o;
                    };
                    const Out a = run(v.data.data(), level),
                              b = run(f.data(), sim::SimdLevel::kScalar);
                    EXPECT_EQ(a.d, b.d);
                    EXPECT_EQ(a.conf, b.conf);
                    EXPECT_EQ(a.winner, b.winner);
                    EXPECT_EQ(a.cost, b.cost);
                    if (uniqueness > 0.0 && nd > 3) {  // the test refuses some pixels
                        EXPECT_GT(std::count(a.winner.begin(), a.winner.end(), -1), 0);
                    }
                }
            }
        }
    }
}

// match_stereo's fused SGM (costs per row, selection per S row) against the same steps on
// stored volumes: census_cost -> sgm_aggregate -> select_disparity -> the check's inputs
// (forward: the integer winners and their costs; diagonal: right_view_disparity) ->
// refine_on_images -> the check, for both check modes.
TEST(SgmFast, FusedPipelineMatchesTheVolumePipeline) {
    PairSpec spec;
    spec.background = 6.3;
    spec.foreground = 17.6;
    StereoPair p = make_pair(spec);
    add_noise(p.left, 3.0, 1);
    add_noise(p.right, 3.0, 2);
    for (const st::LrMode mode : {st::LrMode::kForward, st::LrMode::kDiagonal}) {
        SCOPED_TRACE(mode == st::LrMode::kForward ? "forward" : "diagonal");
        st::StereoOptions o;
        o.max_disparity = 40;
        o.uniqueness = 0.05;
        o.lr_mode = mode;
        o = st::resolve(o);
        const st::StereoResult fused = st::match_stereo(p.left, p.right, o);
        const st::CostVolume16 s =
            st::sgm_aggregate(st::census_cost(p.left, p.right, o.max_disparity, o.census_width,
                                              o.census_height, *o.simd),
                              p.left, {*o.p1, *o.p2, o.p2_gradient});
        st::DisparityMap map =
            st::select_disparity(s, {st::Subpixel::kNone, o.uniqueness}, *o.simd);
        std::vector<int> right_forward;
        if (mode == st::LrMode::kForward) {
            std::vector<int> winner(map.disparity.size(), -1);
            std::vector<double> cost(map.disparity.size(), 0.0);
            for (int y = 0; y < map.height; ++y) {
                for (int x = 0; x < map.width; ++x) {
                    const std::size_t i = static_cast<std::size_t>(y) * map.width + x;
                    if (!std::isfinite(map.disparity[i])) continue;
                    winner[i] = static_cast<int>(map.disparity[i]);
                    cost[i] = s.at(x, y)[winner[i]];
                }
            }
            right_forward = st::forward_right_view(winner, cost, map.width, map.height);
        }
        st::refine_on_images(map.disparity, p.left, p.right, *o.refine_window, *o.refine_cost,
                             *o.subpixel, *o.simd);
        const int rejected =
            mode == st::LrMode::kForward
                ? st::forward_left_right_check(map.disparity, right_forward, map.width, map.height,
                                               o.lr_tolerance_px)
                : st::left_right_check(map.disparity, st::right_view_disparity(s, *o.subpixel),
                                       map.width, map.height, o.lr_tolerance_px);
        EXPECT_GT(rejected, 0);  // the occluded strip left of the box
        EXPECT_EQ(fused.lr_rejected, rejected);
        ASSERT_EQ(fused.disparity.size(), map.disparity.size());
        EXPECT_EQ(
            std::memcmp(fused.disparity.data(), map.disparity.data(), map.disparity.size() * 4), 0);
        for (std::size_t i = 0; i < map.confidence.size(); ++i) {
            if (!std::isfinite(map.disparity[i])) map.confidence[i] = 0.0f;
        }
        EXPECT_EQ(
            std::memcmp(fused.confidence.data(), map.confidence.data(), map.confidence.size() * 4),
            0);
    }
}

}  // namespace
}  // namespace depthsim::testing
