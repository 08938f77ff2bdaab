// The inverse distortion in SIMD lanes (sim/undistort_lanes.h) against the scalar undistort()
// it must reproduce to the bit, on every SIMD level this CPU runs: for lenses with and without
// the rational and thin-prism terms, guesses near and far from the answer, and points beyond
// the fold, where both must refuse; and CameraModel::rays against CameraModel::ray.

#include "sim/undistort_lanes.h"

#include "sim/camera_model.h"
#include "sim/distortion.h"
#include "sim/rng.h"
#include "sim/simd.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <vector>

namespace depthsim::sim {
namespace {

struct NamedLens {
    const char* name;
    Distortion d;
};

std::vector<NamedLens> lenses() {
    NamedLens plumb_bob{"plumb bob", {}};
    plumb_bob.d.k1 = -0.29;
    plumb_bob.d.k2 = 0.11;
    plumb_bob.d.p1 = 0.0012;
    plumb_bob.d.p2 = -0.0008;
    plumb_bob.d.k3 = -0.02;
    const NamedLens full{
        "all twelve coefficients",
        {-0.2, 0.05, 0.001, -0.002, -0.01, 0.1, 0.02, 0.003, 0.001, -0.0005, 0.0008, 0.0002}};
    NamedLens folding{"folds at r = 0.816", {}};
    folding.d.k1 = -0.5;
    return {plumb_bob, full, folding};
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// 1000 distorted points over |x|, |y| <= 1.2 (beyond the folding lens's fold), each with a
// guess: the point itself for a third, the answer nudged by up to 1e-3 for a third (as the
// nearest pixel centre's ray gives), and a far point for the rest.
struct Cases {
    std::vector<double> xd, yd, gx, gy;
};

Cases cases(const Distortion& d) {
    Cases c;
    RandomSequence rng(5, 0, 0, RngPurpose::kPixelSamples, 0, 0);
    for (int i = 0; i < 1000; ++i) {
        const Vec2d undistorted(2.4 * rng.uniform() - 1.2, 2.4 * rng.uniform() - 1.2);
        const Vec2d distorted = distort(d, undistorted);
        c.xd.push_back(distorted.x());
        c.yd.push_back(distorted.y());
        if (i % 3 == 0) {
            c.gx.push_back(distorted.x());
            c.gy.push_back(distorted.y());
        } else if (i % 3 == 1) {
            c.gx.push_back(undistorted.x() + 1e-3 * (rng.uniform() - 0.5));
            c.gy.push_back(undistorted.y() + 1e-3 * (rng.uniform() - 0.5));
        } else {
            c.gx.push_back(undistorted.x() - 0.3);
            c.gy.push_back(undistorted.y() + 0.2);
        }
    }
    return c;
}

TEST(UndistortLanes, EveryLevelGivesTheScalarBits) {
    // The tolerance of CameraModel (1e-9 px at f = 500 px) and an infinite fold for two
    // lenses, the fold radius for the third, so that all of undistort()'s refusals occur.
    const double tolerance = 1e-9 / 500.0;
    for (const NamedLens& lens : lenses()) {
        SCOPED_TRACE(lens.name);
        const Cases c = cases(lens.d);
        const double max_radius = fold_radius(lens.d);
        const std::size_t n = c.xd.size();
        int refused = 0;
        for (const SimdLevel level : supported_simd_levels()) {
            SCOPED_TRACE(to_string(level));
            std::vector<double> x(n), y(n);
            std::vector<std::uint8_t> ok(n);
            undistort_lanes(level, lens.d, {c.xd, c.yd, c.gx, c.gy}, tolerance, max_radius, x, y,
                            ok);
            refused = 0;
            for (std::size_t i = 0; i < n; ++i) {
                const auto expected = undistort(lens.d, Vec2d(c.xd[i], c.yd[i]), tolerance,
                                                max_radius, Vec2d(c.gx[i], c.gy[i]));
                ASSERT_EQ(ok[i] != 0, expected.has_value()) << "point " << i;
                if (!expected) {
                    ++refused;
                    continue;
                }
                ASSERT_TRUE(same_bits(x[i], expected->x()) && same_bits(y[i], expected->y()))
                    << "point " << i << ": " << x[i] << ", " << y[i] << " vs " << expected->x()
                    << ", " << expected->y();
            }
        }
        // Both outcomes occur: lenses that fold within the sampled square refuse the points
        // beyond the fold and solve the others; the one that does not fold solves every point
        // from every guess (a test of the cases, not of the kernel).
        if (max_radius < 1.2 * std::sqrt(2.0)) {
            EXPECT_GT(refused, 0);
            EXPECT_LT(refused, static_cast<int>(n) / 2);
        } else {
            EXPECT_EQ(refused, 0);
        }
    }
}

TEST(UndistortLanes, ZeroDistortionReturnsThePoints) {
    const std::vector<double> xd{0.1, -2.0}, yd{0.3, 5.0}, g{0.0, 0.0};
    std::vector<double> x(2), y(2);
    std::vector<std::uint8_t> ok(2);
    undistort_lanes(SimdLevel::kScalar, Distortion{}, {xd, yd, g, g}, 1e-12, 1.0, x, y, ok);
    EXPECT_EQ(x, xd);
    EXPECT_EQ(y, yd);
    EXPECT_EQ(ok, (std::vector<std::uint8_t>{1, 1}));
}

TEST(CameraModelRays, BatchGivesTheBitsOfOneRayAtATime) {
    Intrinsics k{610.0, 600.0, 322.0, 241.0, 0.0};
    for (const NamedLens& lens : lenses()) {
        SCOPED_TRACE(lens.name);
        const CameraModel model(640, 480, k, lens.d);
        RandomSequence rng(6, 0, 0, RngPurpose::kPixelSamples, 0, 0);
        // Points over the image and a little beyond it (where the folding lens has no ray).
        std::vector<Vec2d> uv;
        for (std::size_t i = 0; i < CameraModel::kMaxBatch; ++i) {
            uv.emplace_back(700.0 * rng.uniform() - 30.0, 540.0 * rng.uniform() - 30.0);
        }
        for (const SimdLevel level : supported_simd_levels()) {
            SCOPED_TRACE(to_string(level));
            std::vector<std::optional<Vec3d>> out(uv.size());
            model.rays(uv, out, level);
            for (std::size_t i = 0; i < uv.size(); ++i) {
                const auto expected = model.ray(uv[i]);
                ASSERT_EQ(out[i].has_value(), expected.has_value()) << "point " << i;
                if (!expected) continue;
                for (int c = 0; c < 3; ++c) {
                    ASSERT_TRUE(same_bits((*out[i])[c], (*expected)[c])) << "point " << i;
                }
            }
        }
    }
}

}  // namespace
}  // namespace depthsim::sim
