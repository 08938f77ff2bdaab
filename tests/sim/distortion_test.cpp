// The lens model against OpenCV's cv::projectPoints, the reference it must match.

#include "sim/distortion.h"

#include "sim/camera_model.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <vector>

namespace depthsim::sim {
namespace {

struct Lens {
    Intrinsics k;
    Distortion d;
    int width = 640;
    int height = 480;
};

// The real lens OpenCV publishes for its left01..14.jpg chessboard images, read
// from tests/data/calibration/opencv_left_intrinsics.yml with OpenCV's own reader.
Lens opencv_left_lens() {
    cv::FileStorage fs(testing::data_path("calibration/opencv_left_intrinsics.yml").string(),
                       cv::FileStorage::READ);
    EXPECT_TRUE(fs.isOpened());
    cv::Mat k, d;
    fs["camera_matrix"] >> k;
    fs["distortion_coefficients"] >> d;
    Lens lens;
    lens.width = static_cast<int>(fs["image_width"]);
    lens.height = static_cast<int>(fs["image_height"]);
    lens.k = {k.at<double>(0, 0), k.at<double>(1, 1), k.at<double>(0, 2), k.at<double>(1, 2), 0.0};
    lens.d.k1 = d.at<double>(0);
    lens.d.k2 = d.at<double>(1);
    lens.d.p1 = d.at<double>(2);
    lens.d.p2 = d.at<double>(3);
    lens.d.k3 = d.at<double>(4);
    return lens;
}

// A synthetic lens using every coefficient OpenCV's 12-term model has.
Lens full_model_lens() {
    Lens lens;
    lens.k = {600.0, 590.0, 330.0, 245.0, 0.0};
    lens.d = {-0.2, 0.05, 0.001, -0.002, -0.01, 0.1, 0.02, 0.003, 0.001, -0.0005, 0.0008, 0.0002};
    return lens;
}

std::vector<double> opencv_coefficients(const Distortion& d) {
    return {d.k1, d.k2, d.p1, d.p2, d.k3, d.k4, d.k5, d.k6, d.s1, d.s2, d.s3, d.s4};
}

std::vector<Vec2d> opencv_project(const Lens& lens, const std::vector<Vec3d>& points) {
    std::vector<cv::Point3d> object;
    for (const Vec3d& p : points) object.emplace_back(p.x(), p.y(), p.z());
    const cv::Mat k =
        (cv::Mat_<double>(3, 3) << lens.k.fx, 0, lens.k.cx, 0, lens.k.fy, lens.k.cy, 0, 0, 1);
    std::vector<cv::Point2d> image;
    cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k,
                      opencv_coefficients(lens.d), image);
    std::vector<Vec2d> out;
    for (const cv::Point2d& p : image) out.emplace_back(p.x, p.y);
    return out;
}

// A grid of camera-frame points covering the field of view out to ~45 degrees.
std::vector<Vec3d> grid_points() {
    std::vector<Vec3d> points;
    for (int i = -20; i <= 20; ++i) {
        for (int j = -15; j <= 15; ++j) {
            points.emplace_back(0.035 * i, 0.033 * j, 1.0 + 0.01 * (i + j + 40));
        }
    }
    return points;
}

void expect_forward_matches_opencv(const Lens& lens) {
    const CameraModel model(lens.width, lens.height, lens.k, lens.d);
    const std::vector<Vec3d> points = grid_points();
    const std::vector<Vec2d> reference = opencv_project(lens, points);
    for (std::size_t i = 0; i < points.size(); ++i) {
        const auto ours = model.project(points[i]);
        ASSERT_TRUE(ours.has_value()) << points[i].transpose();
        // Same formula in double precision: only rounding (~1e-13 px) may differ.
        EXPECT_LT((*ours - reference[i]).norm(), 1e-9) << "point " << points[i].transpose();
    }
}

TEST(Distortion, ForwardModelEqualsOpenCvForRealLens) {
    expect_forward_matches_opencv(opencv_left_lens());
}

TEST(Distortion, ForwardModelEqualsOpenCvForAllTwelveCoefficients) {
    expect_forward_matches_opencv(full_model_lens());
}

TEST(Distortion, JacobianMatchesFiniteDifferences) {
    const Distortion d = full_model_lens().d;
    for (const Vec2d& xy : {Vec2d(0.1, -0.2), Vec2d(-0.45, 0.3), Vec2d(0.6, 0.5)}) {
        Eigen::Matrix2d jacobian;
        distort(d, xy, jacobian);
        constexpr double kH = 1e-6;
        for (int c = 0; c < 2; ++c) {
            Vec2d step = Vec2d::Zero();
            step[c] = kH;
            const Vec2d numeric = (distort(d, xy + step) - distort(d, xy - step)) / (2 * kH);
            // Central differences: truncation error O(h^2) ~ 1e-12, rounding ~1e-10.
            EXPECT_LT((jacobian.col(c) - numeric).norm(), 1e-8) << xy.transpose();
        }
    }
}

TEST(Distortion, EveryPixelRayProjectsBackOntoItsCentre) {
    for (const Lens& lens : {opencv_left_lens(), full_model_lens()}) {
        const CameraModel model(lens.width, lens.height, lens.k, lens.d);
        int missing = 0;
        double worst = 0.0;
        for (int j = 0; j < lens.height; ++j) {
            for (int i = 0; i < lens.width; ++i) {
                const Vec3d& ray = model.pixel_rays()[static_cast<std::size_t>(j) * lens.width + i];
                if (!ray.allFinite()) {
                    ++missing;
                    continue;
                }
                const auto back = model.project(ray * 2.5);
                ASSERT_TRUE(back.has_value());
                worst = std::max(worst, (*back - Vec2d(i, j)).norm());
            }
        }
        EXPECT_EQ(missing, 0) << "both lenses are monotonic over the whole image";
        // The lens really bends rays: the corner ray is far from the pinhole one.
        const Vec3d corner = model.pixel_rays()[0];
        const Vec2d pinhole(lens.k.fx * corner.x() / corner.z() + lens.k.cx,
                            lens.k.fy * corner.y() / corner.z() + lens.k.cy);
        EXPECT_GT(pinhole.norm(), 20.0) << "distortion moves the corner by > 20 px";
        // The inverse is converged to 1e-9 px; projecting back adds only rounding.
        EXPECT_LT(worst, 1e-9);
    }
}

TEST(Distortion, UndistortRejectsPixelsBeyondTheFold) {
    // k1 = -0.5 folds at r = 1/sqrt(3 * 0.5) ~ 0.816, where r (1 + k1 r^2) peaks at
    // 0.544: no ray reaches a distorted radius beyond it.
    Distortion d;
    d.k1 = -0.5;
    EXPECT_NEAR(fold_radius(d), 1.0 / std::sqrt(1.5), 1e-4);  // search step is 1e-4
    EXPECT_FALSE(undistort(d, Vec2d(0.6, 0.0), 1e-14, fold_radius(d)).has_value());
    const auto inside = undistort(d, Vec2d(0.5, 0.0), 1e-14, fold_radius(d));
    ASSERT_TRUE(inside.has_value());
    EXPECT_NEAR(distort(d, *inside).x(), 0.5, 1e-13);
}

TEST(Distortion, SkewShiftsColumnsByRow) {
    Lens lens = opencv_left_lens();
    lens.d = {};
    lens.k.skew = 2.0;
    const CameraModel model(lens.width, lens.height, lens.k, lens.d);
    const auto uv = model.project(Vec3d(0.1, 0.2, 1.0));
    ASSERT_TRUE(uv.has_value());
    EXPECT_NEAR(uv->x(), lens.k.fx * 0.1 + 2.0 * 0.2 + lens.k.cx, 1e-12);
    EXPECT_NEAR(uv->y(), lens.k.fy * 0.2 + lens.k.cy, 1e-12);
    const auto ray = model.ray(*uv);
    ASSERT_TRUE(ray.has_value());
    EXPECT_LT((*ray - Vec3d(0.1, 0.2, 1.0).normalized()).norm(), 1e-12);
}

}  // namespace
}  // namespace depthsim::sim
