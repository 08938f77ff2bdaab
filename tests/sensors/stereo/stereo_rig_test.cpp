// The stereo rig: exact disparity on a plane and a sphere, disparity consistent with
// projecting each view's ground-truth point into the other view, a verged rig's
// geometry, per-view noise, thread-count independence and bad keys.

#include "sensors/stereo/stereo_sensor.h"
#include "sim/camera_model.h"
#include "sim/error.h"
#include "tests/support/stereo_test_scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>

namespace depthsim::sensors {
namespace {

using sim::Vec3d;
using ::testing::HasSubstr;
using namespace stereo_test;

constexpr int kW = 48, kH = 36;
constexpr double kF = 40.0;
constexpr double kBaseline = 0.12;

const sim::Frame& view(const std::vector<SensorFrame>& frames, const std::string& name) {
    for (const SensorFrame& f : frames) {
        if (f.view == name) return f.frame;
    }
    throw std::runtime_error("no view " + name);
}

// Float rounding of f b / Z happens once (the depth is exact to ~1e-12 relative from the
// double-precision hit refinement), so the channel is within one float ulp (6e-8
// relative) of the analytic value; 2.5e-7 allows two ulps.
constexpr double kDisparityRelTol = 2.5e-7;

TEST(StereoRig, DisparityOfAPlaneIsFocalTimesBaselineOverDepth) {
    constexpr double kDepth = 2.5;
    const Loaded l = load(scene_json(plane_at(kDepth), rig_block(kW, kH, kF, kBaseline, "")));
    const auto frames = capture(l);
    ASSERT_EQ(frames.size(), 2u);
    const double expected = kF * kBaseline / kDepth;
    for (const char* name : {"left", "right"}) {
        const auto d = view(frames, name).floats("disparity");
        for (std::size_t i = 0; i < d.size(); ++i) {
            ASSERT_NEAR(d[i], expected, kDisparityRelTol * expected) << name << " pixel " << i;
        }
    }
    EXPECT_EQ(view(frames, "left").metadata()["rig"]["pair_view"], "right");
    EXPECT_EQ(view(frames, "right").metadata()["rig"]["focal_length_px"], kF);
    EXPECT_EQ(view(frames, "left").metadata()["sensor_type"], "stereo");
}

TEST(StereoRig, AMovingPlaneHasTheDisparityAndMasksOfTheExposuresMiddle) {
    // A plane receding at 20 m/s from 2.5 m: the views' ground truth is of the middle of the
    // 10 ms exposure (Z = 2.6 m), and so are the visibility masks traced between the views.
    const std::string receding = R"({"shape": "plane", "size_m": [100, 100],
        "transform": {"translation_m": [0, 0, 2.5]}, "motion": {"velocity_m_s": [0, 0, 20]}})";
    const Loaded l = load(scene_json(receding, rig_block(kW, kH, kF, kBaseline, "")));
    const auto frames = capture(l);
    const double expected = kF * kBaseline / 2.6;
    for (const char* name : {"left", "right"}) {
        const sim::Frame& f = view(frames, name);
        const auto d = f.floats("disparity");
        const auto nonocc = f.floats("mask.nonocc");
        for (std::size_t i = 0; i < d.size(); ++i) {
            ASSERT_NEAR(d[i], expected, kDisparityRelTol * expected) << name << " pixel " << i;
            // In the image's middle the point is in the other view, and nothing hides it:
            // traced at the frame's start (the plane 0.1 m nearer) it would be.
            const int x = static_cast<int>(i % kW);
            if (x >= 6 && x < kW - 6) {
                ASSERT_EQ(nonocc[i], 1.0f) << name << " pixel " << i;
            }
        }
    }
}

TEST(StereoRig, AMovingRigCarriesItsViewsAboutTheLeftCamera) {
    // The rig approaches a wall 2.5 m away at 10 m/s while turning about the left camera's
    // vertical axis at 30 deg/s: at the exposure's middle (5 ms) the left camera is 5 cm
    // nearer and turned 0.15 deg, and the right camera sits at that rotation of (b, 0, 0)
    // from it, not turned about its own centre.
    const Loaded l =
        load(scene_json(plane_at(2.5), rig_block(kW, kH, kF, kBaseline,
                                                 R"("motion": {"velocity_m_s": [0, 0, 10],
                                    "angular_velocity_deg_s": [0, 30, 0]})")));
    const auto frames = capture(l);
    const auto pose = [&](const char* name) {
        const auto& m = view(frames, name).metadata()["world_from_camera"];
        sim::Mat4d out;
        for (int r = 0; r < 4; ++r) {
            for (int c = 0; c < 4; ++c) out(r, c) = m[r][c].get<double>();
        }
        return out;
    };
    const double angle = sim::radians(30.0) * 0.005;
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle, sim::Vec3d::UnitY()).toRotationMatrix();
    const sim::Mat4d left = pose("left"), right = pose("right");
    EXPECT_TRUE((left.topLeftCorner<3, 3>().isApprox(turn, 1e-12)));
    EXPECT_NEAR((left.block<3, 1>(0, 3) - sim::Vec3d(0, 0, 0.05)).norm(), 0.0, 1e-12);
    const sim::Vec3d expected_right = sim::Vec3d(0, 0, 0.05) + turn * sim::Vec3d(kBaseline, 0, 0);
    EXPECT_NEAR((right.block<3, 1>(0, 3) - expected_right).norm(), 0.0, 1e-12);
    EXPECT_TRUE((right.topLeftCorner<3, 3>().isApprox(turn, 1e-12)));
    // The ground truth is of that moment: pixel (24, 18) of the left view, camera ray
    // ((24 - 23.5) / f, (18 - 17.5) / f, 1), turned, meets the wall 2.45 m ahead.
    const sim::Vec3d ray = turn * sim::Vec3d(0.5 / kF, 0.5 / kF, 1.0).normalized();
    const auto range = view(frames, "left").floats("range");
    // Float rounding of a 2.45 m range: 1.2e-7 m.
    EXPECT_NEAR(range[18 * kW + 24], 2.45 / ray.z(), 3e-7);
}

TEST(StereoRig, DisparityOfASphereMatchesTheAnalyticIntersection) {
    const Vec3d centre(0.05, -0.02, 1.5);
    constexpr double kRadius = 0.4;
    const std::string sphere = fmt::format(
        R"({{"shape": "sphere", "radius_m": {}, "transform": {{"translation_m": [{}, {}, {}]}}}})",
        kRadius, centre.x(), centre.y(), centre.z());
    const Loaded l = load(scene_json(sphere, rig_block(kW, kH, kF, kBaseline, "")));
    const auto frames = capture(l);
    const sim::CameraModel model(kW, kH, {kF, kF, 0.5 * (kW - 1), 0.5 * (kH - 1), 0.0}, {});
    int hits = 0;
    for (int k = 0; k < 2; ++k) {
        const Vec3d origin(k * kBaseline, 0.0, 0.0);
        const auto d = view(frames, k == 0 ? "left" : "right").floats("disparity");
        for (int i = 0; i < kW * kH; ++i) {
            const Vec3d ray = model.pixel_rays()[i];
            // |o + t ray - c|^2 = r^2 with a unit ray: the nearer root.
            const Vec3d oc = origin - centre;
            const double b = oc.dot(ray);
            const double disc = b * b - (oc.squaredNorm() - kRadius * kRadius);
            if (disc < 1e-6) {  // a miss, or too close to the silhouette to be sure
                if (disc < -1e-6) {
                    EXPECT_FALSE(std::isfinite(d[i])) << i;
                }
                continue;
            }
            const double z = (-b - std::sqrt(disc)) * ray.z();
            const double expected = kF * kBaseline / z;
            ASSERT_NEAR(d[i], expected, kDisparityRelTol * expected) << "view " << k << " px " << i;
            ++hits;
        }
    }
    EXPECT_GT(hits, 300);
}

// x_right = x_left - d and x_left = x_right + d: each view's ground-truth point, moved
// into the pair camera's frame and projected with the shared intrinsics, lands d pixels
// along the row. Float disparities of ~5 px are good to 5e-7 px; 1e-5 px leaves margin.
TEST(StereoRig, DisparityAgreesWithProjectingTheGroundTruthPointIntoThePairView) {
    const std::string objects = plane_at(3.0) + "," +
                                R"({"shape": "sphere", "radius_m": 0.3,
                                    "transform": {"translation_m": [0.1, 0.1, 1.6]}})";
    const Loaded l = load(scene_json(objects, rig_block(kW, kH, kF, kBaseline, "")));
    const auto frames = capture(l);
    const sim::CameraModel model(kW, kH, {kF, kF, 0.5 * (kW - 1), 0.5 * (kH - 1), 0.0}, {});
    for (int k = 0; k < 2; ++k) {
        const sim::Frame& f = frames[k].frame;
        const double sign = k == 0 ? -1.0 : 1.0;  // the pair camera's x offset, in baselines
        const auto d = f.floats("disparity");
        const auto px = f.floats("P.X"), py = f.floats("P.Y"), pz = f.floats("P.Z");
        for (int i = 0; i < kW * kH; ++i) {
            const auto uv = model.project(Vec3d(px[i] + sign * kBaseline, py[i], pz[i]));
            ASSERT_TRUE(uv.has_value());
            // P is stored in float (1e-7 m at 3 m: 1.5e-6 px at f = 40); 1e-5 px is safe.
            EXPECT_NEAR(uv->x(), (i % kW) + sign * d[i], 1e-5) << "view " << k << " px " << i;
            EXPECT_NEAR(uv->y(), i / kW, 1e-5);
        }
    }
}

// A verged rig: the right camera turned 4 degrees about its y axis. Its pose is
// world_from_left * [R_y | (b, 0, 0)]; every right-view point lies on the plane and
// projects back onto its own pixel, and a left-view point is non-occluded exactly when
// it projects inside the right image (no occluder in this scene).
TEST(StereoRig, VergedRigGeometryIsConsistentInBothViews) {
    constexpr double kYawDeg = -4.0;
    constexpr double kDepth = 2.0;
    const Loaded l = load(scene_json(
        plane_at(kDepth), rig_block(kW, kH, kF, kBaseline,
                                    fmt::format(R"("right_rotation_deg": [0, {}, 0])", kYawDeg))));
    const auto frames = capture(l);
    const sim::Frame& right = view(frames, "right");
    const auto& rig = right.metadata()["rig"];
    EXPECT_FALSE(rig["rectified"].get<bool>());
    EXPECT_EQ(right.find("disparity"), nullptr);
    sim::Affine3d world_from_right = sim::Affine3d::Identity();
    world_from_right.linear() =
        Eigen::AngleAxisd(sim::radians(kYawDeg), Vec3d::UnitY()).toRotationMatrix();
    world_from_right.translation() = Vec3d(kBaseline, 0.0, 0.0);
    const auto& m = right.metadata()["world_from_camera"];
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
            EXPECT_NEAR(m[r][c].get<double>(), world_from_right.matrix()(r, c), 1e-15);
        }
    }
    const sim::CameraModel model(kW, kH, {kF, kF, 0.5 * (kW - 1), 0.5 * (kH - 1), 0.0}, {});
    const auto px = right.floats("P.X"), py = right.floats("P.Y"), pz = right.floats("P.Z");
    for (int i = 0; i < kW * kH; ++i) {
        const Vec3d p_right(px[i], py[i], pz[i]);
        EXPECT_NEAR((world_from_right * p_right).z(), kDepth, 1e-6) << i;  // float P: 1e-7 m
        const auto uv = model.project(p_right);
        ASSERT_TRUE(uv.has_value());
        EXPECT_NEAR(uv->x(), i % kW, 1e-4);  // float P at 2 m: ~1e-6 px
        EXPECT_NEAR(uv->y(), i / kW, 1e-4);
    }
    const sim::Frame& left = view(frames, "left");
    const auto lx = left.floats("P.X"), ly = left.floats("P.Y"), lz = left.floats("P.Z");
    const auto nonocc = left.floats("mask.nonocc");
    int outside = 0;
    for (int i = 0; i < kW * kH; ++i) {
        const auto uv = model.project(world_from_right.inverse() * Vec3d(lx[i], ly[i], lz[i]));
        const bool inside =
            uv && uv->x() >= -0.5 && uv->x() < kW - 0.5 && uv->y() >= -0.5 && uv->y() < kH - 0.5;
        if (uv && std::fabs(uv->x() + 0.5) < 1e-4) continue;  // on the image border
        if (uv && std::fabs(uv->x() - kW + 0.5) < 1e-4) continue;
        EXPECT_EQ(nonocc[i], inside ? 1.0f : 0.0f) << i;
        outside += inside ? 0 : 1;
    }
    EXPECT_GT(outside, 0);  // the test sees both cases
}

TEST(StereoRig, ThreeCamerasPairWithTheirLeftNeighbour) {
    const Loaded l =
        load(scene_json(plane_at(2.0), rig_block(16, 12, 10.0, 0.1, R"("cameras": 3)")));
    const auto frames = capture(l);
    ASSERT_EQ(frames.size(), 3u);
    EXPECT_EQ(frames[2].view, "cam2");
    EXPECT_EQ(frames[2].frame.metadata()["rig"]["pair_view"], "right");
    EXPECT_NEAR(frames[2].frame.metadata()["world_from_camera"][0][3].get<double>(), 0.2, 1e-15);
}

// Each view has its own noise: on a uniform Lambertian plane lit head-on by a
// directional light, the temporal noise of each view (raw DN minus K times the expected
// electrons) is uncorrelated between the views. With N = 1728 pixel pairs the sample
// correlation of independent noise has standard deviation 1/sqrt(N) = 0.024; shared
// noise would give 1. The bound is 4 standard deviations.
TEST(StereoRig, ViewsHaveIndependentNoise) {
    const Loaded l = load(scene_json(
        plane_at(2.0, 100.0, 0.0, R"({"model": "lambertian", "base_color": [0.5, 0.5, 0.5]})"),
        rig_block(kW, kH, kF, kBaseline, R"("exposure_s": 0.003,
            "render": {"samples_per_pixel": 1, "max_bounces": 1, "pixel_filter": "point"})"),
        R"({"type": "directional", "direction": [0, 0, 1], "irradiance_w_m2": 3})"));
    const auto frames = capture(l);
    const double gain = 0.25;  // the pixel model's default K (DN/e-)
    std::vector<double> noise[2];
    for (int k = 0; k < 2; ++k) {
        const auto raw = frames[k].frame.uints("raw");
        const auto e = frames[k].frame.floats("electrons_mean");
        for (int i = 0; i < kW * kH; ++i) {
            ASSERT_GT(e[i], 500.0f);    // well lit
            ASSERT_LT(e[i], 15000.0f);  // below the 20000 e- full well
            noise[k].push_back(raw[i] - gain * e[i]);
        }
    }
    const auto mean = [](const std::vector<double>& v) {
        double s = 0.0;
        for (double x : v) s += x;
        return s / v.size();
    };
    const double m0 = mean(noise[0]), m1 = mean(noise[1]);
    double c01 = 0.0, c00 = 0.0, c11 = 0.0;
    for (std::size_t i = 0; i < noise[0].size(); ++i) {
        c01 += (noise[0][i] - m0) * (noise[1][i] - m1);
        c00 += (noise[0][i] - m0) * (noise[0][i] - m0);
        c11 += (noise[1][i] - m1) * (noise[1][i] - m1);
    }
    // Shot noise of ~5000 e- is ~70 e- = 18 DN rms: clearly there.
    EXPECT_GT(std::sqrt(c00 / noise[0].size()), 5.0);
    EXPECT_LT(std::fabs(c01 / std::sqrt(c00 * c11)), 4.0 / std::sqrt(double(kW * kH)));
}

std::vector<std::string> channel_bytes(const std::vector<SensorFrame>& frames) {
    std::vector<std::string> out;
    for (const SensorFrame& f : frames) {
        for (const sim::Channel& c : f.frame.channels()) {
            std::visit(
                [&](const auto& v) {
                    out.emplace_back(reinterpret_cast<const char*>(v.data()),
                                     v.size() * sizeof(v[0]));
                },
                c.data);
        }
    }
    return out;
}

TEST(StereoRig, OutputIsIdenticalOnOneAndTwoThreads) {
    const std::string objects =
        plane_at(3.0, 100.0, 0.0, R"({"texture": {"type": "value_noise", "scale": 0.1}})") +
        R"(, {"shape": "sphere", "radius_m": 0.3,
                                    "transform": {"translation_m": [0.1, 0.1, 1.6]}})";
    const Loaded l = load(scene_json(
        objects, rig_block(kW, kH, kF, kBaseline, R"("render": {"samples_per_pixel": 2})")));
    std::vector<std::string> one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = channel_bytes(capture(l));
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = channel_bytes(capture(l));
    }
    ASSERT_EQ(one.size(), two.size());
    EXPECT_GT(one.size(), 30u);
    for (std::size_t i = 0; i < one.size(); ++i) EXPECT_TRUE(one[i] == two[i]) << "channel " << i;
}

std::string load_error(const std::string& extra, const std::string& distortion = "") {
    std::string block = rig_block(8, 6, 5.0, 0.1, extra);
    if (!distortion.empty()) block.insert(block.size() - 1, ", " + distortion);
    try {
        load(scene_json(plane_at(2.0), block));
    } catch (const sim::ConfigError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(StereoRig, RejectsBadKeysWithTheirPath) {
    EXPECT_THAT(load_error(R"("cameras": 1)"), HasSubstr("/sensors/0/cameras: must be"));
    EXPECT_THAT(load_error(R"("disc": {"width_px": 4})"),
                HasSubstr("/sensors/0/disc/width_px: must be odd, got 4"));
    EXPECT_THAT(load_error(R"("disc": {"gap": 4})"), HasSubstr("/sensors/0/disc/gap: unknown key"));
    EXPECT_THAT(load_error(R"("right_rotation_deg": [0, 1])"),
                HasSubstr("/sensors/0/right_rotation_deg"));
    EXPECT_THAT(load_error(R"("middlebury_image": "raw")"),
                HasSubstr("/sensors/0/middlebury_image: only with \"middlebury\": true"));
    EXPECT_THAT(load_error(R"("middlebury": true, "middlebury_image": "jpeg")"),
                HasSubstr("/sensors/0/middlebury_image"));
    EXPECT_THAT(load_error(R"("middlebury": true)", R"("distortion": {"k1": 0.1})"),
                HasSubstr("/sensors/0/middlebury: needs a rectified rig"));
    EXPECT_THAT(load_error(R"("middlebury": true, "image": false)"),
                HasSubstr("/sensors/0/middlebury: needs \"image\" and \"ground_truth\" true"));
    EXPECT_THAT(load_error(R"("baseline": 0.1)"), HasSubstr("/sensors/0/baseline: unknown key"));
    std::string block = rig_block(8, 6, 5.0, -0.1, "");
    try {
        load(scene_json(plane_at(2.0), block));
        ADD_FAILURE() << "negative baseline accepted";
    } catch (const sim::ConfigError& e) {
        EXPECT_THAT(e.what(), HasSubstr("/sensors/0/baseline_m: must be > 0, got -0.1"));
    }
}

}  // namespace
}  // namespace depthsim::sensors
