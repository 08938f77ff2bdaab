// Optical and scene flow ground truth (sensors/camera/flow_ground_truth.h) against closed
// forms: a translating fronto-parallel plane (fx v dt / Z), a camera turning about its
// centre (the homography K R K^-1), an occluder moving over a still plane (flow.valid is 0
// exactly where it covers the plane in the next frame), and a still scene (exactly 0).

#include "sim/pose.h"
#include "sim/scene.h"
#include "tests/support/scene_loading.h"
#include "tests/support/skinned_quad.h"

#include <gtest/gtest.h>

#include <cmath>

namespace depthsim::sensors {
namespace {

using sim::Vec3d;

constexpr int kWidth = 64, kHeight = 48;
constexpr double kFx = 100.0;
constexpr double kPeriod = 0.1;

// The camera block: 64 x 48 pinhole, fx = fy = 100, at the origin looking down +z, ground
// truth with flow, no image; `extra` adds keys.
std::string camera_block(const std::string& extra = "") {
    return R"({"name": "cam", "type": "camera", "width": 64, "height": 48,
        "intrinsics": {"fx": 100, "fy": 100, "cx": 31.5, "cy": 23.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
        "image": false, "flow": true)" +
           extra + "}";
}

struct Rendered {
    sim::Frame frame;
    sim::Frame next;  // the same camera one frame later (no flow asked of it)
};

// Loads `objects` and the camera, renders frame 0 (t = 0) and the ground truth of frame 1.
Rendered render(const std::string& objects, const std::string& camera_extra = "",
                const std::string& assets = "[]") {
    const testing::LoadedScene l =
        testing::load_scene(R"({"objects": )" + objects + R"(, "assets": )" + assets +
                            R"(, "sensors": [)" + camera_block(camera_extra) + "]}");
    const Sensor& sensor = *l.sensors.at(0);
    const sim::Scene& scene = *l.scene;
    FrameRequest request;
    request.frame_period_s = kPeriod;
    Rendered out{sensor.capture(*scene.posed(0.0), request).front().frame, sim::Frame(1, 1)};
    request.frame = 1;
    request.time_s = kPeriod;
    out.next = sensor.capture(*scene.posed(kPeriod), request).front().frame;
    return out;
}

float at(const sim::Frame& f, const char* channel, int i, int j) {
    return f.floats(channel)[static_cast<std::size_t>(j) * kWidth + i];
}

// Rounding to float of flows of a few pixels (6e-8 relative) and of the double-precision
// geometry (1e-12): 1e-4 px is the issue's bound with two orders of magnitude to spare.
constexpr double kFlowTolerance = 1e-4;

const char* kWall = R"({"shape": "plane", "size_m": [6, 6], "name": "wall",
    "transform": {"translation_m": [0, 0, 4]}})";

TEST(FlowGroundTruth, TranslatingPlaneMovesByFxVDtOverZ) {
    const Rendered r = render(R"([{"shape": "plane", "size_m": [6, 6],
        "transform": {"translation_m": [0, 0, 4]}, "motion": {"velocity_m_s": [0.5, 0, 0]}}])");
    // The camera looks down +z with y up in the world, so its x axis is the world's -x:
    // the plane moves left in the image, by fx v dt / Z = 1.25 px.
    const double expected = -kFx * 0.5 * kPeriod / 4.0;
    for (int j = 0; j < kHeight; ++j) {
        for (int i = 0; i < kWidth; ++i) {
            ASSERT_NEAR(at(r.frame, "flow.u", i, j), expected, kFlowTolerance) << i << "," << j;
            ASSERT_NEAR(at(r.frame, "flow.v", i, j), 0.0, kFlowTolerance);
            ASSERT_NEAR(at(r.frame, "flow_back.u", i, j), -expected, kFlowTolerance);
            ASSERT_NEAR(at(r.frame, "sflow.X", i, j), -0.05, 1e-7);  // float rounding of 0.05
            ASSERT_NEAR(at(r.frame, "sflow.Y", i, j), 0.0, 1e-7);
            ASSERT_NEAR(at(r.frame, "sflow.Z", i, j), 0.0, 1e-7);
            // Column 0 moves to u = -1.25, past the image's edge at -0.5; column 63 came
            // from u = 64.25.
            EXPECT_EQ(at(r.frame, "flow.valid", i, j), i == 0 ? 0.0f : 1.0f);
            EXPECT_EQ(at(r.frame, "flow_back.valid", i, j), i == kWidth - 1 ? 0.0f : 1.0f);
        }
    }
}

TEST(FlowGroundTruth, ASkinnedQuadFollowsItsJointLikeATranslatingPlane) {
    // The quad deforms (a skinned mesh), but its one joint translates it at 0.5 m/s at z = 4:
    // the flow of the translating plane, found through the triangle and barycentrics (1 s into
    // the clip, so that the previous frame is inside it too).
    const testing::ScratchDir dir;
    const auto gltf = testing::write_skinned_quad(dir, Vec3d(0, 0, 4), Vec3d(0.5, 0, 0));
    const Rendered r = render(
        "[]", "",
        R"([{"gltf": ")" + gltf.string() +
            R"(", "gltf_animation": {"name": "slide", "time_offset_s": 1, "loop": false}}])");
    const double expected = -kFx * 0.5 * kPeriod / 4.0;
    for (int j = 0; j < kHeight; ++j) {
        for (int i = 1; i < kWidth; ++i) {
            ASSERT_NEAR(at(r.frame, "flow.u", i, j), expected, kFlowTolerance) << i << "," << j;
            ASSERT_NEAR(at(r.frame, "flow.v", i, j), 0.0, kFlowTolerance);
            ASSERT_NEAR(at(r.frame, "flow_back.u", i, j), -expected, kFlowTolerance);
            ASSERT_NEAR(at(r.frame, "sflow.X", i, j), -0.05, 1e-6);  // float vertices at 3 m
            ASSERT_EQ(at(r.frame, "flow.valid", i, j), 1.0f);
        }
    }
}

TEST(FlowGroundTruth, TurningCameraFollowsTheHomographyKRKinv) {
    const Rendered r = render(std::string("[") + kWall + "]",
                              R"(, "motion": {"angular_velocity_deg_s": [0, 10, 0]})");
    // The camera's world rotation turns by R_w = Ry(10 deg/s * t); a point's camera
    // coordinates at t' are L^T R_w^T L X (L = world_from_camera's rotation at t = 0), so the
    // image maps by H = K L^T R_w^T L K^-1.
    const sim::Affine3d pose = *sim::look_at(Vec3d::Zero(), Vec3d(0, 0, 1), Vec3d(0, 1, 0));
    const sim::Mat3d l = pose.linear();
    sim::Mat3d k;
    k << kFx, 0, 31.5, 0, kFx, 23.5, 0, 0, 1;
    for (const double dt : {kPeriod, -kPeriod}) {
        const sim::Mat3d rw =
            Eigen::AngleAxisd(sim::radians(10.0) * dt, Vec3d::UnitY()).toRotationMatrix();
        const sim::Mat3d h = k * l.transpose() * rw.transpose() * l * k.inverse();
        const char* u_name = dt > 0 ? "flow.u" : "flow_back.u";
        const char* v_name = dt > 0 ? "flow.v" : "flow_back.v";
        for (int j = 0; j < kHeight; j += 3) {
            for (int i = 0; i < kWidth; i += 3) {
                const Vec3d mapped = h * Vec3d(i, j, 1.0);
                ASSERT_NEAR(at(r.frame, u_name, i, j), mapped.x() / mapped.z() - i, kFlowTolerance)
                    << i << "," << j << " dt " << dt;
                ASSERT_NEAR(at(r.frame, v_name, i, j), mapped.y() / mapped.z() - j, kFlowTolerance);
            }
        }
    }
    // The wall stands still: its scene flow is exactly 0 whatever the camera does.
    for (float s : r.frame.floats("sflow.X")) ASSERT_EQ(s, 0.0f);
    for (float s : r.frame.floats("sflow.Z")) ASSERT_EQ(s, 0.0f);
}

TEST(FlowGroundTruth, ValidIsZeroExactlyWhereAnOccluderCoversThePointNextFrame) {
    // A 0.4 m box 1.8 m in front of the camera moving right at 2 m/s (0.2 m a frame)
    // in front of the still wall.
    const Rendered r = render(std::string("[") + kWall + R"(,
        {"shape": "box", "size_m": [0.4, 0.4, 0.4], "name": "box",
         "transform": {"translation_m": [-0.1, 0.05, 2]}, "motion": {"velocity_m_s": [2, 0, 0]}}])");
    const auto instance_now = r.frame.uints("instance");
    const auto instance_next = r.next.uints("instance");
    int covered = 0;
    for (std::size_t k = 0; k < instance_now.size(); ++k) {
        const int i = static_cast<int>(k % kWidth), j = static_cast<int>(k / kWidth);
        if (instance_now[k] != 1) continue;  // the wall (1-based id 1) at t
        // The wall is still and so is the camera: its point stays on the same pixel ray,
        // hidden exactly where the box is what that pixel sees next frame.
        const bool hidden = instance_next[k] == 2;
        covered += hidden;
        EXPECT_EQ(at(r.frame, "flow.valid", i, j), hidden ? 0.0f : 1.0f) << i << "," << j;
        EXPECT_EQ(at(r.frame, "flow.u", i, j), 0.0f);
    }
    EXPECT_GT(covered, 50);  // the box uncovers and covers a band of columns
    // The box's own front face (z = 1.8 m) moves by fx v dt / Z, to the left in the
    // image (the camera's x is the world's -x).
    const int i = 37, j = 23;
    ASSERT_EQ(instance_now[static_cast<std::size_t>(j) * kWidth + i], 2u);
    EXPECT_NEAR(at(r.frame, "flow.u", i, j), -kFx * 0.2 / 1.8, kFlowTolerance);
    EXPECT_EQ(at(r.frame, "flow.valid", i, j), 1.0f);
}

TEST(FlowGroundTruth, StillSceneAndCameraGiveExactlyZero) {
    const Rendered r = render(std::string("[") + kWall + "]");
    for (const char* c :
         {"flow.u", "flow.v", "flow_back.u", "flow_back.v", "sflow.X", "sflow.Y", "sflow.Z"}) {
        for (float value : r.frame.floats(c)) ASSERT_EQ(value, 0.0f) << c;
    }
    for (float value : r.frame.floats("flow.valid")) ASSERT_EQ(value, 1.0f);
}

TEST(FlowGroundTruth, PixelsWithoutASurfaceAreNaN) {
    // A small sphere: most pixels see nothing.
    const Rendered r = render(R"([{"shape": "sphere", "radius_m": 0.3,
        "transform": {"translation_m": [0, 0, 3]}}])");
    EXPECT_TRUE(std::isnan(at(r.frame, "flow.u", 0, 0)));
    EXPECT_TRUE(std::isnan(at(r.frame, "sflow.Z", 0, 0)));
    EXPECT_EQ(at(r.frame, "flow.valid", 0, 0), 0.0f);
    EXPECT_EQ(at(r.frame, "flow.u", 32, 24), 0.0f);
}

}  // namespace
}  // namespace depthsim::sensors
