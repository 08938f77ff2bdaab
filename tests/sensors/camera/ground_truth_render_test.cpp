// Analytic ground truth: a plane at a known distance and a sphere, through a
// strongly distorted real lens, checked pixel by pixel; and the image grid checked
// against OpenCV's projectPoints.

#include "sensors/camera/ground_truth_render.h"

#include "scenes/shapes.h"
#include "sim/camera_model.h"
#include "sim/pose.h"
#include "sim/scene.h"
#include "tests/support/opencv_left_camera.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <memory>

namespace depthsim::sensors {
namespace {

using sim::Vec2d;
using sim::Vec3d;

// OpenCV's left sample camera (tests/support/opencv_left_camera.h).
constexpr int kWidth = testing::kLeftWidth;
constexpr int kHeight = testing::kLeftHeight;
const sim::Intrinsics kLeftK = testing::left_intrinsics();
using testing::left_distortion;

std::uint32_t add_material(sim::SceneDesc& desc) {
    desc.materials.push_back(sim::Material{});
    return static_cast<std::uint32_t>(desc.materials.size() - 1);
}

void add_instance(sim::SceneDesc& desc, sim::Geometry geometry, const sim::Affine3d& xf) {
    sim::Prototype p;
    p.geometries.push_back(std::move(geometry));
    desc.prototypes.push_back(std::move(p));
    desc.instances.push_back(
        sim::Instance{"i", static_cast<std::uint32_t>(desc.prototypes.size() - 1), xf});
}

struct Render {
    sim::Frame frame{kWidth, kHeight};
    std::vector<Vec3d> points;  // camera frame, double precision
};

Render render(const sim::Scene& scene, const sim::CameraModel& model, const sim::Affine3d& pose) {
    Render r;
    GroundTruthOptions options;
    options.points_cam = &r.points;
    render_ground_truth(scene, model, pose, options, r.frame);
    return r;
}

TEST(CameraRender, PlaneAtKnownDistanceHasExactDepthThroughDistortedLens) {
    constexpr double kDistance = 3.0;
    sim::SceneDesc desc;
    const auto m = add_material(desc);
    sim::Affine3d xf = sim::Affine3d::Identity();
    xf.translation() = Vec3d(0.0, 0.0, kDistance);
    add_instance(desc, scenes::make_plane(Vec2d(100.0, 100.0), m), xf);
    const sim::Scene scene(std::move(desc));
    const sim::CameraModel model(kWidth, kHeight, kLeftK, left_distortion());
    const sim::Affine3d pose = *sim::look_at(Vec3d::Zero(), Vec3d::UnitZ(), Vec3d::UnitY());
    const Render r = render(scene, model, pose);

    const auto z = r.frame.floats("Z");
    const auto range = r.frame.floats("range");
    const auto nz = r.frame.floats("N.Z");
    const auto instance = r.frame.uints("instance");
    for (std::size_t i = 0; i < r.frame.pixel_count(); ++i) {
        const Vec3d& p = r.points[i];
        // Double-precision refinement of the hit: 1e-6 relative is the bound;
        // the error is rounding of the float32 channel (6e-8 relative).
        ASSERT_NEAR(p.z(), kDistance, 1e-9 * kDistance) << "pixel " << i;
        ASSERT_NEAR(z[i], kDistance, 1e-6 * kDistance) << "pixel " << i;
        ASSERT_NEAR(range[i], p.norm(), 1e-6 * p.norm()) << "pixel " << i;
        // The plane faces the camera: normal (0, 0, -1) in the camera frame.
        ASSERT_NEAR(nz[i], -1.0, 1e-6);
        ASSERT_EQ(instance[i], 1u);
    }
    // Range grows off-axis: at the corner it is Z / cos(angle), clearly > Z.
    EXPECT_GT(range[0], 1.25 * kDistance);
}

TEST(CameraRender, SphereSeenFromAnObliquePoseHasExactRange) {
    const Vec3d centre(0.3, -0.2, 2.0);
    constexpr double kRadius = 1.5;
    sim::SceneDesc desc;
    sim::Sphere sphere;
    sphere.center = centre;
    sphere.radius = kRadius;
    sphere.material = add_material(desc);
    add_instance(desc, sphere, sim::Affine3d::Identity());
    const sim::Scene scene(std::move(desc));
    const sim::CameraModel model(kWidth, kHeight, kLeftK, left_distortion());
    const sim::Affine3d pose = *sim::look_at(Vec3d(1.0, 0.8, -2.5), centre, Vec3d(0.1, 1.0, 0.0));
    const Render r = render(scene, model, pose);

    const auto range = r.frame.floats("range");
    const auto z = r.frame.floats("Z");
    const Vec3d centre_cam = pose.inverse() * centre;
    const Vec3d camera_centre = pose.translation();
    int hits = 0;
    for (int j = 0; j < kHeight; ++j) {
        for (int i = 0; i < kWidth; ++i) {
            const std::size_t index = static_cast<std::size_t>(j) * kWidth + i;
            const Vec3d& d = model.pixel_rays()[index];
            // Analytic nearest root of |t d - c|^2 = r^2 for the unit pixel ray d.
            const double b = d.dot(centre_cam);
            const double disc = b * b - (centre_cam.squaredNorm() - kRadius * kRadius);
            if (disc < 0.0) {
                ASSERT_TRUE(std::isinf(range[index])) << i << "," << j;
                continue;
            }
            // Pixels whose ray grazes the silhouette within float precision may miss.
            if (disc < 1e-6) continue;
            const double expected = b - std::sqrt(disc);
            ++hits;
            ASSERT_NEAR(range[index], expected, 1e-6 * expected) << i << "," << j;
            ASSERT_NEAR(z[index], expected * d.z(), 1e-6 * expected) << i << "," << j;
            // The point in the world lies on the sphere (double precision, 1e-9 m).
            const Vec3d world = pose * r.points[index];
            ASSERT_NEAR((world - centre).norm(), kRadius, 1e-9) << i << "," << j;
            EXPECT_LT((world - camera_centre).norm() - expected, 1e-9);
        }
    }
    EXPECT_GT(hits, kWidth * kHeight / 4) << "the sphere fills a good part of the view";
}

TEST(CameraRender, GroundTruthPointsProjectOntoPixelCentresWithOpenCv) {
    sim::SceneDesc desc;
    const auto m = add_material(desc);
    sim::Affine3d tilted = sim::Affine3d::Identity();
    tilted.linear() = Eigen::AngleAxisd(0.4, Vec3d(1, 1, 0).normalized()).toRotationMatrix();
    tilted.translation() = Vec3d(0.1, 0.0, 2.0);
    add_instance(desc, scenes::make_plane(Vec2d(20.0, 20.0), m), tilted);
    const sim::Scene scene(std::move(desc));
    const sim::Distortion d = left_distortion();
    const sim::CameraModel model(kWidth, kHeight, kLeftK, d);
    const Render r =
        render(scene, model, *sim::look_at(Vec3d::Zero(), Vec3d::UnitZ(), Vec3d::UnitY()));

    std::vector<cv::Point3d> object;
    std::vector<Vec2d> centres;
    for (int j = 0; j < kHeight; ++j) {
        for (int i = 0; i < kWidth; ++i) {
            const Vec3d& p = r.points[static_cast<std::size_t>(j) * kWidth + i];
            if (!p.allFinite()) continue;
            object.emplace_back(p.x(), p.y(), p.z());
            centres.emplace_back(i, j);
        }
    }
    ASSERT_EQ(object.size(), static_cast<std::size_t>(kWidth * kHeight));
    const cv::Mat k =
        (cv::Mat_<double>(3, 3) << kLeftK.fx, 0, kLeftK.cx, 0, kLeftK.fy, kLeftK.cy, 0, 0, 1);
    std::vector<cv::Point2d> image;
    cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k,
                      std::vector<double>{d.k1, d.k2, d.p1, d.p2, d.k3}, image);
    double worst = 0.0;
    for (std::size_t n = 0; n < image.size(); ++n) {
        worst =
            std::max(worst, std::hypot(image[n].x - centres[n].x(), image[n].y - centres[n].y()));
    }
    // Points lie exactly on the pixel's ray (P = t * ray in double); the ray was
    // converged to 1e-9 px, so 1e-6 px leaves a margin of 1000 for rounding.
    EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace depthsim::sensors
