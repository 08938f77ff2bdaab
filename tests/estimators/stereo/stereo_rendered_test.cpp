// Stereo matching on pairs rendered by the stereo rig with the default camera (vignetting
// on): a value-noise textured plane (sub-pixel accuracy against the rig's exact disparity),
// and two scenes with occlusions and depth edges (a sphere in front of a wall; two boxes, one
// turned, in front of a wall) side by side with OpenCV's StereoSGBM on the same 8-bit images,
// scored on the rig's mask.nonocc (tests/estimators/stereo/rendered_stereo_pairs.h).

#include "estimators/stereo/disparity_error.h"
#include "estimators/stereo/stereo_matcher.h"
#include "tests/estimators/stereo/rendered_stereo_pairs.h"

#include <gtest/gtest.h>

namespace depthsim::testing {
namespace {

using namespace rendered_stereo;

st::StereoResult ours(const RenderedPair& p, st::StereoOptions o = {}) {
    o.max_disparity = kMaxDisparity;
    return st::match_stereo(p.left, p.right, st::resolve(o));
}

// --paths 5: the one-pass SGM, with the default refinement.
st::StereoOptions five_paths() {
    st::StereoOptions o;
    o.paths = 5;
    return o;
}

TEST(StereoRendered, TexturedPlaneSubPixelDisparity) {
    // A plane at 1.37 m: disparity f b / Z = 13.14 px, a fractional value. With vignetting a
    // point is up to ~12% darker in one view than in the other near the image edges (the
    // cos^4 falloff at its two image positions, 13 px apart), and at 16 samples per pixel
    // the aperture-sampled falloff leaves a few per cent of per-pixel render noise.
    const RenderedPair p = render(rig::plane_at(1.37, 20.0, 0.0, kNoise), 16);
    const st::StereoResult r = ours(p);
    const st::DisparityErrorStats s = st::score_disparity(r.disparity, p.truth, p.nonocc);
    ASSERT_GT(s.scored_pixels, static_cast<std::size_t>(kW * kH / 2));
    // The criterion: sub-pixel disparity error < 0.1 px on a rendered textured plane
    // (measured 0.085 px with the default 13 x 13 zero-mean SAD; 0.18 px with a 5 x 5 one,
    // whose fit follows the render noise).
    EXPECT_LT(s.average_error_px, 0.1) << st::summary(s);
    EXPECT_LT(static_cast<double>(s.invalid_pixels) / s.scored_pixels, 0.02) << st::summary(s);
    // Plain SAD over the same window is biased by the brightness step between the views
    // (measured 0.235 px): what makes the zero-mean cost necessary here.
    st::StereoOptions sad;
    sad.refine_cost = st::RefinementCost::kSad;
    const st::DisparityErrorStats biased =
        st::score_disparity(ours(p, sad).disparity, p.truth, p.nonocc);
    EXPECT_GT(biased.average_error_px, s.average_error_px + 0.1) << st::summary(biased);
    // The same criterion for --paths 5 (measured 0.070 px).
    const st::DisparityErrorStats five =
        st::score_disparity(ours(p, five_paths()).disparity, p.truth, p.nonocc);
    EXPECT_LT(five.average_error_px, 0.1) << st::summary(five);
}

// Our SGM (the default, or with `options`) against SGBM_3WAY as OpenCV's
// samples/cpp/stereo_match.cpp configures it for grey images (P1 = 8 bs^2, P2 = 32 bs^2,
// uniquenessRatio 10, speckleWindowSize 100, speckleRange 32, disp12MaxDiff 1,
// preFilterCap 63) with its default blockSize 3 and the usual larger 5 and 7: our bad-1.0 on
// the non-occluded pixels (no estimate counts as bad for both) must be no worse than any of
// them on the same images.
void expect_no_worse_than_sgbm(const RenderedPair& p, const st::StereoOptions& options = {}) {
    const st::StereoResult r = ours(p, options);
    const st::DisparityErrorStats s = st::score_disparity(r.disparity, p.truth, p.nonocc);
    ASSERT_GT(s.scored_pixels, static_cast<std::size_t>(kW * kH / 3));
    for (int block : {3, 5, 7}) {
        SgbmConfig c;
        c.block = block;
        const st::DisparityErrorStats theirs = st::score_disparity(sgbm(p, c), p.truth, p.nonocc);
        EXPECT_LE(s.bad_1, theirs.bad_1) << "blockSize " << block << "\nours: " << st::summary(s)
                                         << "\nSGBM: " << st::summary(theirs);
    }
}

TEST(StereoRendered, SgmNoWorseThanSgbmOnASphereBeforeAWall) {
    // A textured wall at 2 m, a textured sphere at 0.9 m (a curved surface, occlusions and a
    // depth edge of 11 px). Measured bad-1: ours 3.75% (--paths 5: 3.68%); SGBM 5.29% (bs 3),
    // 4.35% (5), 3.93% (7).
    const RenderedPair p = render(sphere_and_wall(), 16);
    expect_no_worse_than_sgbm(p);
    expect_no_worse_than_sgbm(p, five_paths());
}

TEST(StereoRendered, SgmNoWorseThanSgbmOnBoxesBeforeAWall) {
    // Slanted faces, two depth layers and thin occluded strips. Measured bad-1: ours 2.69%
    // (--paths 5: 2.72%); SGBM 3.07% (bs 3), 3.15% (5), 2.97% (7).
    const RenderedPair p = render(boxes_and_wall(), 16);
    expect_no_worse_than_sgbm(p);
    expect_no_worse_than_sgbm(p, five_paths());
}

}  // namespace
}  // namespace depthsim::testing
