// The stereo masks: mask.nonocc against an independent analytic visibility check
// (segment-sphere intersection and pinhole image bounds written here, no Embree),
// and mask.disc against Middlebury's definition, directly and on a rendered step.

#include "sensors/stereo/stereo_masks.h"

#include "tests/support/stereo_test_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace depthsim::sensors {
namespace {

using sim::Vec3d;
using namespace stereo_test;

constexpr int kW = 64, kH = 48;
constexpr double kF = 50.0;
constexpr double kBaseline = 0.2;

// Signed distance to the sphere's surface of the segment from a to b, excluding a
// relative margin at both ends: < 0 if the open segment enters the sphere.
double segment_clearance(const Vec3d& a, const Vec3d& b, const Vec3d& c, double r) {
    const Vec3d d = b - a;
    constexpr double kMargin = 1e-6;
    const double t = std::clamp((c - a).dot(d) / d.squaredNorm(), kMargin, 1.0 - kMargin);
    return (a + t * d - c).norm() - r;
}

TEST(StereoMasks, NonOccludedAgreesWithAnAnalyticVisibilityCheck) {
    const Vec3d centre(0.1, 0.0, 1.2);
    constexpr double kRadius = 0.2;
    constexpr double kWall = 2.5;
    const std::string objects =
        plane_at(kWall) + fmt::format(R"(, {{"shape": "sphere", "radius_m": {},
            "transform": {{"translation_m": [{}, {}, {}]}}}})",
                                      kRadius, centre.x(), centre.y(), centre.z());
    const Loaded l =
        load(scene_json(objects, rig_block(kW, kH, kF, kBaseline, R"("image": false)")));
    const auto frames = capture(l);
    const double cx = 0.5 * (kW - 1), cy = 0.5 * (kH - 1);
    int occluded_by_sphere = 0, outside = 0, visible = 0, ambiguous = 0;
    for (int k = 0; k < 2; ++k) {
        const sim::Frame& f = frames[k].frame;
        const Vec3d own(k * kBaseline, 0.0, 0.0), other((1 - k) * kBaseline, 0.0, 0.0);
        const auto px = f.floats("P.X"), py = f.floats("P.Y"), pz = f.floats("P.Z");
        const auto nonocc = f.floats("mask.nonocc");
        for (int i = 0; i < kW * kH; ++i) {
            if (!std::isfinite(pz[i])) {
                EXPECT_EQ(nonocc[i], 0.0f);
                continue;
            }
            // The exact point: the float P is re-projected onto its surface along the ray.
            const Vec3d p = own + Vec3d(px[i], py[i], pz[i]);
            const Vec3d q = p - other;  // in the other camera's frame (no rotation)
            const double u = kF * q.x() / q.z() + cx, v = kF * q.y() / q.z() + cy;
            // Pixel footprint bounds; skip points within 1e-3 px of them (float P).
            const double border = std::min({u + 0.5, kW - 0.5 - u, v + 0.5, kH - 0.5 - v});
            const double clearance = segment_clearance(p, other, centre, kRadius);
            // A point on the sphere itself: only its far side blocks the view.
            const bool on_sphere = std::fabs((p - centre).norm() - kRadius) < 1e-5;
            bool blocked = clearance < 0.0;
            if (on_sphere) blocked = (p - centre).dot(other - p) < 0.0;
            const bool unsure =
                std::fabs(border) < 1e-3 || (!on_sphere && std::fabs(clearance) < 1e-5) ||
                (on_sphere &&
                 std::fabs((p - centre).normalized().dot((other - p).normalized())) < 1e-4);
            if (unsure) {
                ++ambiguous;
                continue;
            }
            const bool expected = border > 0.0 && !blocked;
            EXPECT_EQ(nonocc[i], expected ? 1.0f : 0.0f) << "view " << k << " pixel " << i;
            if (border <= 0.0)
                ++outside;
            else if (blocked)
                ++occluded_by_sphere;
            else
                ++visible;
        }
    }
    // The scene shows all three cases; ambiguous pixels (within float rounding of a
    // boundary) are a handful at most.
    EXPECT_GT(occluded_by_sphere, 20);
    EXPECT_GT(outside, 20);
    EXPECT_GT(visible, 1000);
    EXPECT_LT(ambiguous, 10);
}

// Middlebury's definition written out directly: 1 where some pixel within the
// Chebyshev radius (width - 1) / 2 has a 4-neighbour with a jump > gap or a
// known/unknown change.
std::vector<float> disc_by_definition(std::span<const float> d, int w, int h, double gap,
                                      int width) {
    const auto at = [&](int x, int y) { return d[static_cast<std::size_t>(y) * w + x]; };
    const auto jump = [&](float a, float b) {
        if (std::isfinite(a) != std::isfinite(b)) return true;
        return std::isfinite(a) && std::fabs(double(a) - double(b)) > gap;
    };
    const auto edge = [&](int x, int y) {
        const int nx[4] = {1, -1, 0, 0}, ny[4] = {0, 0, 1, -1};
        for (int n = 0; n < 4; ++n) {
            const int X = x + nx[n], Y = y + ny[n];
            if (X >= 0 && X < w && Y >= 0 && Y < h && jump(at(x, y), at(X, Y))) return true;
        }
        return false;
    };
    const int r = width / 2;
    std::vector<float> out(d.size(), 0.0f);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy) {
                for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx) {
                    if (edge(xx, yy)) out[static_cast<std::size_t>(y) * w + x] = 1.0f;
                }
            }
        }
    }
    return out;
}

TEST(StereoMasks, DiscontinuityOfAStepIsTheDilatedJump) {
    constexpr int w = 30, h = 10;
    std::vector<float> d(w * h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) d[y * w + x] = x < 12 ? 10.0f : 7.5f;  // jump 2.5 > 2
    }
    const auto mask = discontinuity_mask(d, w, h, 2.0, 9);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            // Jump pixels are x = 11 and 12; dilated by 4 on each side: 7..16.
            EXPECT_EQ(mask[y * w + x], x >= 7 && x <= 16 ? 1.0f : 0.0f) << x << "," << y;
        }
    }
    std::vector<float> small(d);
    for (float& v : small) v = v < 9.0f ? 8.5f : v;  // jump 1.5 <= 2: no discontinuity
    for (float v : discontinuity_mask(small, w, h, 2.0, 9)) EXPECT_EQ(v, 0.0f);
}

TEST(StereoMasks, RenderedStepEdgeMatchesTheDefinition) {
    // A near panel covering part of a far wall: disparity jumps from f b / 1 to f b / 3.
    const std::string objects = plane_at(3.0) + "," + plane_at(1.0, 0.5, 0.1);
    const Loaded l = load(scene_json(
        objects, rig_block(kW, kH, kF, kBaseline,
                           R"("image": false, "disc": {"gap_px": 1.5, "width_px": 5})")));
    const auto frames = capture(l);
    for (const SensorFrame& f : frames) {
        const auto d = f.frame.floats("disparity");
        const auto mask = f.frame.floats("mask.disc");
        const auto expected = disc_by_definition(d, kW, kH, 1.5, 5);
        int ones = 0;
        for (int i = 0; i < kW * kH; ++i) {
            EXPECT_EQ(mask[i], expected[i]) << f.view << " pixel " << i;
            ones += mask[i] == 1.0f;
        }
        // The panel's outline (25 px square at f = 50, 0.5 m at 1 m) dilated by 2 px.
        EXPECT_GT(ones, 4 * 25 * 3);
        EXPECT_LT(ones, kW * kH / 2);
        EXPECT_EQ(f.frame.metadata()["rig"]["disc"]["width_px"], 5);
    }
}

}  // namespace
}  // namespace depthsim::sensors
