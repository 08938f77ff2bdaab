// Plane sweep on synthetic views of an analytic textured plane: every view's pixel value
// is the texture at the point where the ray through its centre meets the plane, so the
// true depth of every reference pixel is known in closed form.

#include "estimators/multiview/plane_sweep.h"

#include "sim/error.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

namespace depthsim::estimators {
namespace {

using sim::Vec3d;

constexpr int kWidth = 160;
constexpr int kHeight = 120;
constexpr double kFocalPx = 150.0;

struct Plane {
    Vec3d point;           // world
    Vec3d normal;          // world, unit
    Vec3d axis_a, axis_b;  // in-plane unit axes for texture coordinates
};

// A band-limited texture (wavelengths 0.09-0.21 m, 7-16 px at 2 m): smooth enough for
// bilinear resampling, rich enough for a unique match in every window.
double texture(double a, double b) {
    const double two_pi = 2.0 * std::numbers::pi;
    return 0.5 + 0.15 * std::sin(two_pi * a / 0.13 + 0.3) + 0.12 * std::sin(two_pi * b / 0.17) +
           0.1 * std::sin(two_pi * (a + 0.6 * b) / 0.09 + 1.1) +
           0.08 * std::cos(two_pi * (0.7 * a - b) / 0.21);
}

sim::CameraModel model() {
    return sim::CameraModel(kWidth, kHeight,
                            {kFocalPx, kFocalPx, (kWidth - 1) / 2.0, (kHeight - 1) / 2.0, 0.0}, {});
}

CalibratedView view_at(const Vec3d& position, const Plane& plane) {
    CalibratedView view{model(), sim::Affine3d::Identity(), {}};
    view.world_from_camera.translation() = position;
    view.image.resize(static_cast<std::size_t>(kWidth) * kHeight);
    for (std::size_t p = 0; p < view.image.size(); ++p) {
        const Vec3d dir = view.model.pixel_rays()[p];  // camera = world rotation here
        const double t = plane.normal.dot(plane.point - position) / plane.normal.dot(dir);
        const Vec3d hit = position + t * dir - plane.point;
        view.image[p] = static_cast<float>(texture(hit.dot(plane.axis_a), hit.dot(plane.axis_b)));
    }
    return view;
}

// True z-depth of every reference pixel (reference camera at the origin).
std::vector<double> true_depth(const Plane& plane) {
    const sim::CameraModel m = model();
    std::vector<double> z(m.pixel_rays().size());
    for (std::size_t p = 0; p < z.size(); ++p) {
        const Vec3d dir = m.pixel_rays()[p];
        z[p] = (plane.normal.dot(plane.point) / plane.normal.dot(dir)) * dir.z();
    }
    return z;
}

std::vector<CalibratedView> rig(const Plane& plane) {
    // Baselines along x and y so no texture direction is ambiguous.
    return {view_at({0.0, 0.0, 0.0}, plane), view_at({0.1, 0.0, 0.0}, plane),
            view_at({-0.1, 0.0, 0.0}, plane), view_at({0.0, 0.08, 0.0}, plane)};
}

struct ErrorStats {
    double median_rel = 0.0;
    double valid_share = 0.0;
};

ErrorStats errors(const PlaneSweepResult& result, const std::vector<double>& truth) {
    std::vector<double> rel;
    for (std::size_t p = 0; p < truth.size(); ++p) {
        if (result.invalid[p] == 0)
            rel.push_back(std::fabs(result.depth_m[p] - truth[p]) / truth[p]);
    }
    ErrorStats s;
    s.valid_share = static_cast<double>(rel.size()) / truth.size();
    if (rel.empty()) return s;
    std::nth_element(rel.begin(), rel.begin() + rel.size() / 2, rel.end());
    s.median_rel = rel[rel.size() / 2];
    return s;
}

const Plane kFronto{{0.0, 0.0, 2.0}, {0.0, 0.0, -1.0}, {1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}};

TEST(PlaneSweep, FrontoParallelPlaneDepthWithinAFractionOfAPlaneStep) {
    PlaneSweepOptions o;
    o.depth_min_m = 1.0;
    o.depth_max_m = 5.0;
    o.planes = 96;
    const PlaneSweepResult result = plane_sweep(rig(kFronto), 0, o);
    const ErrorStats s = errors(result, true_depth(kFronto));
    // Inverse-depth step (1/1 - 1/5) / 95 = 8.4e-3 /m, i.e. 1.7% of depth at 2 m (0.13 px
    // of disparity on the 0.1 m baselines). Near its minimum the NCC cost of a smooth
    // texture is close to a parabola in inverse depth, so its vertex is far finer than the
    // grid (measured: 4e-5); the limit, 3% of a step, fails as soon as the refinement or
    // the warp is off by a sizeable fraction of a step.
    EXPECT_LT(s.median_rel, 5e-4);
    // Only the window-radius border (3 px of 160x120) and pixels whose window leaves some
    // view are lost: at least 85% remain.
    EXPECT_GT(s.valid_share, 0.85);
}

TEST(PlaneSweep, SadCostAlsoRecoversThePlane) {
    PlaneSweepOptions o;
    o.depth_min_m = 1.0;
    o.depth_max_m = 5.0;
    o.planes = 96;
    o.cost = SweepCost::kSad;
    o.max_cost = 0.05;  // image units: the texture spans about 0.1..0.9
    const ErrorStats s = errors(plane_sweep(rig(kFronto), 0, o), true_depth(kFronto));
    // SAD is not a smooth function of the plane offset (closer to a V than a parabola),
    // so the parabola's vertex is coarser than with NCC (measured: 7e-4); within an
    // eighth of a step (2e-3).
    EXPECT_LT(s.median_rel, 2e-3);
    EXPECT_GT(s.valid_share, 0.85);
}

TEST(PlaneSweep, SlantedPlaneIsFoundWithItsNormal) {
    const double angle = sim::radians(50.0);
    const Vec3d normal(std::sin(angle), 0.0, -std::cos(angle));
    const Plane slanted{
        {0.0, 0.0, 2.0}, normal, Vec3d(std::cos(angle), 0.0, std::sin(angle)), {0.0, 1.0, 0.0}};
    const std::vector<CalibratedView> views = rig(slanted);
    PlaneSweepOptions o;
    o.depth_min_m = 1.0;
    o.depth_max_m = 6.0;
    o.planes = 96;
    const ErrorStats fronto = errors(plane_sweep(views, 0, o), true_depth(slanted));
    // Camera-frame normal, facing either way (the sweep does not care about its sign).
    o.normals = {Vec3d(0.0, 0.0, 1.0), -normal};
    const PlaneSweepResult both = plane_sweep(views, 0, o);
    const ErrorStats with_normal = errors(both, true_depth(slanted));
    std::size_t picked = 0, valid = 0;
    for (std::size_t p = 0; p < both.invalid.size(); ++p) {
        if (both.invalid[p] != 0) continue;
        ++valid;
        picked += both.normal_index[p] == 1;
    }
    // The fronto-parallel windows straddle a depth range on a 50-degree slant, so their
    // matches are blurred; the right normal makes every window one plane again.
    EXPECT_LT(with_normal.median_rel, 0.5 * fronto.median_rel);
    // Measured: 3.1e-3 fronto-parallel only, 5.1e-4 with the normal.
    EXPECT_LT(with_normal.median_rel, 1.5e-3);
    // Where the two hypotheses' windows agree within the resampling error either may win
    // (measured: the right normal wins 90% of valid pixels).
    EXPECT_GT(static_cast<double>(picked) / valid, 0.8);
}

TEST(PlaneSweep, TexturelessPixelsAreInvalid) {
    std::vector<CalibratedView> views = rig(kFronto);
    for (auto& v : views) std::fill(v.image.begin(), v.image.end(), 0.5f);
    PlaneSweepOptions o;
    o.planes = 16;
    const PlaneSweepResult result = plane_sweep(views, 0, o);
    std::size_t textureless = 0;
    for (std::size_t p = 0; p < result.invalid.size(); ++p) {
        EXPECT_NE(result.invalid[p], 0u) << p;
        textureless += result.invalid[p] == static_cast<std::uint32_t>(SweepInvalid::kTextureless);
        EXPECT_FALSE(std::isfinite(result.depth_m[p]) && result.invalid[p] != 0);
    }
    EXPECT_GT(textureless, result.invalid.size() / 2);
}

TEST(PlaneSweep, SameResultOnOneAndTwoThreads) {
    PlaneSweepOptions o;
    o.planes = 24;
    o.depth_min_m = 1.0;
    o.depth_max_m = 5.0;
    const std::vector<CalibratedView> views = rig(kFronto);
    PlaneSweepResult one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = plane_sweep(views, 0, o);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = plane_sweep(views, 0, o);
    }
    ASSERT_EQ(one.depth_m.size(), two.depth_m.size());
    for (std::size_t p = 0; p < one.depth_m.size(); ++p) {
        ASSERT_EQ(std::memcmp(&one.depth_m[p], &two.depth_m[p], sizeof(float)), 0) << p;
    }
}

TEST(PlaneSweep, RefusesBadOptions) {
    const std::vector<CalibratedView> views = rig(kFronto);
    const auto refuses = [&](PlaneSweepOptions o, std::size_t reference, const char* what) {
        try {
            plane_sweep(views, reference, o);
            ADD_FAILURE() << "accepted: " << what;
        } catch (const sim::UsageError& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    PlaneSweepOptions o;
    refuses(o, 4, "--reference");
    o.depth_min_m = 0.0;
    refuses(o, 0, "--depth-min");
    o = {};
    o.planes = 2;
    refuses(o, 0, "--planes");
    o = {};
    o.window_radius = 0;
    refuses(o, 0, "--window-radius");
    o = {};
    o.normals = {Vec3d(1.0, 0.0, 0.0)};
    refuses(o, 0, "--normal");
    std::vector<CalibratedView> one{views[0]};
    EXPECT_THROW(plane_sweep(one, 0, {}), sim::UsageError);
}

}  // namespace
}  // namespace depthsim::estimators
