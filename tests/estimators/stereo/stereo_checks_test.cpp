// Left-right check, occlusion filling, confidence and uniqueness on a foreground box in
// front of a background plane (an occluded strip of known width), and thread-count
// invariance of every method.

#include "estimators/stereo/left_right_check.h"
#include "estimators/stereo/occlusion_fill.h"
#include "estimators/stereo/stereo_matcher.h"
#include "tests/support/stereo_pairs.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>

namespace depthsim::testing {
namespace {

namespace st = estimators::stereo;

PairSpec box_spec() {
    PairSpec spec;
    spec.background = 6.0;
    spec.foreground = 18.0;  // occluded strip: 12 px left of the box
    return spec;
}

st::StereoOptions sgm() {
    st::StereoOptions o;
    o.max_disparity = 32;
    return st::resolve(o);
}

// Counts the pixels of the occluded strip (x in [x0 - 12, x0), box rows, right of the image's
// unmatched left border) and of the visible background that are invalid.
struct Invalid {
    double strip = 0.0;
    double visible = 0.0;
};

Invalid invalid_fractions(const std::vector<float>& d, const StereoPair& p) {
    const PairSpec s = box_spec();
    std::size_t strip = 0, strip_bad = 0, vis = 0, vis_bad = 0;
    for (int y = s.box.y0 + 4; y < s.box.y1 - 4; ++y) {
        for (int x = 0; x < s.width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * s.width + x;
            const bool bad = !std::isfinite(d[i]);
            if (x >= s.box.x0 - 12 && x < s.box.x0) {
                ++strip;
                strip_bad += bad;
            } else if (p.nonocc[i] > 0.5f && x > 40) {
                ++vis;
                vis_bad += bad;
            }
        }
    }
    return {static_cast<double>(strip_bad) / strip, static_cast<double>(vis_bad) / vis};
}

TEST(StereoLeftRight, FlagsTheOccludedStrip) {
    const StereoPair p = make_pair(box_spec());
    const st::StereoResult r = st::match_stereo(p.left, p.right, sgm());
    const Invalid f = invalid_fractions(r.disparity, p);
    // The strip has no true match: nearly all of it fails the check (a pixel or two at its
    // edges may match by chance); visible pixels nearly all pass.
    EXPECT_GT(f.strip, 0.85);
    EXPECT_LT(f.visible, 0.03);
    EXPECT_GT(r.lr_rejected, 0);
}

TEST(StereoLeftRight, WithoutTheCheckTheStripIsKept) {
    const StereoPair p = make_pair(box_spec());
    st::StereoOptions o = sgm();
    o.lr_check = false;
    const st::StereoResult r = st::match_stereo(p.left, p.right, o);
    EXPECT_LT(invalid_fractions(r.disparity, p).strip, 0.05);  // only uniqueness could remove
}

TEST(StereoLeftRight, ToleranceDecides) {
    // Analytic: left d = 3 at x = 5 maps to right x = 2, whose disparity is 4.5.
    std::vector<float> left(8, std::numeric_limits<float>::infinity()), right(8, 0.0f);
    left[5] = 3.0f;
    right[2] = 4.5f;
    std::vector<float> strict = left, loose = left;
    EXPECT_EQ(st::left_right_check(strict, right, 8, 1, 1.0), 1);
    EXPECT_FALSE(std::isfinite(strict[5]));
    EXPECT_EQ(st::left_right_check(loose, right, 8, 1, 1.5), 0);
    EXPECT_EQ(loose[5], 3.0f);
}

TEST(StereoFill, LeavesNoHoleAndUsesTheBackground) {
    const StereoPair p = make_pair(box_spec());
    st::StereoOptions o = sgm();
    o.fill = true;
    const st::StereoResult r = st::match_stereo(p.left, p.right, o);
    EXPECT_GT(r.filled, 0);
    const PairSpec s = box_spec();
    std::size_t strip = 0, strip_bg = 0;
    for (int y = 0; y < s.height; ++y) {
        for (int x = 0; x < s.width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * s.width + x;
            ASSERT_TRUE(std::isfinite(r.disparity[i])) << x << ", " << y;
            if (y >= s.box.y0 + 4 && y < s.box.y1 - 4 && x >= s.box.x0 - 10 && x < s.box.x0 - 2) {
                ++strip;
                strip_bg += std::abs(r.disparity[i] - s.background) <= 1.0 ? 1 : 0;
            }
        }
    }
    // Background propagation fills the occluded strip with the background's disparity
    // (within 1 px), not the box's; the median keeps it there.
    EXPECT_GT(static_cast<double>(strip_bg) / strip, 0.95);
}

TEST(StereoFill, RowWithoutAValidPixelTakesTheNearestRow) {
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<float> d = {inf, 2.0f, inf, inf, inf, inf, 5.0f, inf, inf};
    const st::GreyImage image{3, 3, std::vector<float>(9, 100.0f)};
    st::fill_occlusions(d, image, {1, 10.0, 4.0});
    for (float v : d) EXPECT_TRUE(std::isfinite(v));
    // Row 0: 2 everywhere; row 2: 5; row 1 (empty) copies row 0 (tie: the upper row), then
    // the weighted median of its 3 x 3 neighbourhood (six 2s, three 5s) is 2.
    EXPECT_EQ(d[4], 2.0f);
    EXPECT_EQ(d[7], 5.0f);
}

TEST(StereoConfidence, LowerOnTexturelessRegion) {
    PairSpec spec;
    spec.background = 6.0;
    spec.flat = {70, 40, 120, 90};
    StereoPair p = make_pair(spec);
    add_noise(p.left, 3.0, 1);  // sensor noise: the flat square's costs are noise, not 0
    add_noise(p.right, 3.0, 2);
    st::StereoOptions o;
    o.method = st::StereoMethod::kBm;
    o.max_disparity = 32;
    o.lr_check = false;
    const st::StereoResult r = st::match_stereo(p.left, p.right, st::resolve(o));
    double flat = 0.0, textured = 0.0;
    std::size_t nf = 0, nt = 0;
    for (int y = 10; y < spec.height - 10; ++y) {
        for (int x = 40; x < spec.width - 10; ++x) {
            const float c = r.confidence[static_cast<std::size_t>(y) * spec.width + x];
            if (x >= 80 && x < 110 && y >= 50 && y < 80) {  // well inside the flat square
                flat += c;
                ++nf;
            } else if (!spec.flat.contains(x + 8, y) && !spec.flat.contains(x - 8, y) &&
                       !spec.flat.contains(x, y + 8) && !spec.flat.contains(x, y - 8)) {
                textured += c;
                ++nt;
            }
        }
    }
    flat /= nf;
    textured /= nt;
    // Inside the square every disparity's SAD is the noise alone, so the best and second-best
    // costs are close and the peak ratio near 0; on texture the wrong disparities cost the
    // texture's contrast. A factor 3 separates them.
    EXPECT_LT(flat * 3.0, textured) << "flat " << flat << " textured " << textured;
}

TEST(StereoConfidence, UniquenessRemovesAmbiguousPixels) {
    PairSpec spec;
    spec.background = 6.0;
    spec.flat = {70, 40, 120, 90};
    const StereoPair p = make_pair(spec);
    st::StereoOptions o = st::resolve([] {
        st::StereoOptions b;
        b.method = st::StereoMethod::kBm;
        b.max_disparity = 32;
        b.uniqueness = 0.15;
        b.lr_check = false;
        return b;
    }());
    const st::StereoResult r = st::match_stereo(p.left, p.right, o);
    std::size_t flat_invalid = 0, flat = 0, tex_invalid = 0, tex = 0;
    for (int y = 10; y < spec.height - 10; ++y) {
        for (int x = 40; x < spec.width - 10; ++x) {
            const bool invalid =
                !std::isfinite(r.disparity[static_cast<std::size_t>(y) * spec.width + x]);
            if (x >= 80 && x < 110 && y >= 50 && y < 80) {
                ++flat;
                flat_invalid += invalid;
            } else if (x < 60 || y < 30) {
                ++tex;
                tex_invalid += invalid;
            }
        }
    }
    // SAD on a constant square is 0 at every d: no unique winner anywhere inside.
    EXPECT_GT(static_cast<double>(flat_invalid) / flat, 0.95);
    EXPECT_LT(static_cast<double>(tex_invalid) / tex, 0.05);
}

class StereoThreads : public ::testing::TestWithParam<st::StereoMethod> {};

TEST_P(StereoThreads, SameBitsOnOneAndTwoThreads) {
    const StereoPair p = make_pair(box_spec());
    st::StereoOptions o;
    o.method = GetParam();
    o.max_disparity = 32;
    if (o.method == st::StereoMethod::kAsw) o.window = 9;
    o.fill = true;
    o = st::resolve(o);
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        return st::match_stereo(p.left, p.right, o);
    };
    const st::StereoResult a = run(1), b = run(2);
    ASSERT_EQ(a.disparity.size(), b.disparity.size());
    EXPECT_EQ(std::memcmp(a.disparity.data(), b.disparity.data(), a.disparity.size() * 4), 0);
    EXPECT_EQ(std::memcmp(a.confidence.data(), b.confidence.data(), a.confidence.size() * 4), 0);
    EXPECT_EQ(a.valid, b.valid);
}

INSTANTIATE_TEST_SUITE_P(All, StereoThreads,
                         ::testing::Values(st::StereoMethod::kBm, st::StereoMethod::kAsw,
                                           st::StereoMethod::kSgm),
                         [](const auto& test_info) { return st::to_string(test_info.param); });

}  // namespace
}  // namespace depthsim::testing
