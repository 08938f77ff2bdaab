// Pyramidal Lucas–Kanade (estimators/flow/lucas_kanade.h) on image pairs with a known
// translation: a smooth texture sampled analytically at shifted positions, so the true flow
// is the shift at every pixel. A small shift is recovered on one level, a large one only
// through the pyramid; a flat image has no trackable point.

#include "estimators/flow/lucas_kanade.h"

#include "estimators/scoring/flow_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace depthsim::estimators::flow {
namespace {

// A smooth texture of three plane waves (up to 0.46 rad/px), grey levels 30 .. 226.
double smooth(double x, double y) {
    return 128.0 + 40.0 * std::sin(0.31 * x + 0.17 * y) +
           30.0 * std::sin(0.13 * x - 0.27 * y + 1.0) + 28.0 * std::sin(0.21 * x + 0.4 * y + 2.0);
}

// A texture with coarse (0.05 rad/px) and fine (up to 0.9 rad/px) waves, as real images have
// both: a large shift aliases the fine waves for a single level, the coarse ones carry the
// pyramid.
double broad(double x, double y) {
    return 128.0 + 30.0 * std::sin(0.05 * x + 0.03 * y) +
           30.0 * std::sin(0.04 * x - 0.09 * y + 1.0) + 25.0 * std::sin(0.2 * x + 0.12 * y + 2.0) +
           20.0 * std::sin(0.7 * x - 0.5 * y + 0.3) + 15.0 * std::sin(0.45 * x + 0.8 * y + 1.1);
}

// `texture` moved by (du, dv): the second image shows at (x, y) what was at (x - du, y - dv).
template <typename F>
GreyImage image(int w, int h, double du, double dv, F texture) {
    GreyImage g{w, h, std::vector<float>(static_cast<std::size_t>(w) * h)};
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            g.pixels[static_cast<std::size_t>(y) * w + x] =
                static_cast<float>(texture(x - du, y - dv));
        }
    }
    return g;
}

// The metrics inside a margin (the window and the shift reach past the border there).
scoring::FlowMetrics inside(const FlowField& f, double du, double dv, int margin) {
    const std::size_t n = f.u.size();
    std::vector<float> gu(n, static_cast<float>(du)), gv(n, static_cast<float>(dv));
    std::vector<std::uint8_t> region(n, 0);
    for (int y = margin; y < f.height - margin; ++y) {
        for (int x = margin; x < f.width - margin; ++x) region[y * f.width + x] = 1;
    }
    return scoring::flow_metrics(f.u, f.v, gu, gv, region);
}

TEST(LucasKanade, ASmallShiftIsRecoveredToAFewHundredthsOfAPixel) {
    // 1.3 px right, 0.7 px up: within one level's reach. Bilinear warps of the 0.46 rad/px
    // wave err by up to omega^2 / 8 = 2.6 % of its amplitude, which moves the solution by
    // ~0.02 px (measured 0.017); 0.03 px bounds it.
    const FlowField f = lucas_kanade_dense(image(64, 48, 0.0, 0.0, smooth),
                                           image(64, 48, 1.3, -0.7, smooth), {.levels = 0});
    const scoring::FlowMetrics m = inside(f, 1.3, -0.7, 10);
    EXPECT_EQ(m.missing, 0.0);
    EXPECT_LT(m.epe, 0.03);
}

TEST(LucasKanade, ALargeShiftNeedsThePyramid) {
    // 12.4 px and -8.3 px: one level locks onto the aliased fine waves; three levels see
    // 1.6 px at the top. The goal on textured regions: EPE <= 0.1 px (measured
    // 0.009 px inside a margin of 24 px, where no level's window reaches past the border).
    const GreyImage a = image(112, 84, 0.0, 0.0, broad), b = image(112, 84, 12.4, -8.3, broad);
    const scoring::FlowMetrics pyramid =
        inside(lucas_kanade_dense(a, b, {.levels = 3}), 12.4, -8.3, 24);
    EXPECT_LT(pyramid.epe, 0.1);
    EXPECT_EQ(pyramid.r1, 0.0);
    const scoring::FlowMetrics one =
        inside(lucas_kanade_dense(a, b, {.levels = 0, .iterations = 5}), 12.4, -8.3, 24);
    EXPECT_GT(one.epe, 1.0);  // the test can tell the two apart
}

TEST(LucasKanade, AFlatImageHasNoTrackablePoint) {
    GreyImage flat{32, 24, std::vector<float>(32 * 24, 100.0f)};
    const FlowField f = lucas_kanade_dense(flat, flat);
    for (float u : f.u) ASSERT_TRUE(std::isnan(u));
}

}  // namespace
}  // namespace depthsim::estimators::flow
