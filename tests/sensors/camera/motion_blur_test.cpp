// Motion blur (sensors/camera/camera_image.h, Shutter; sim::Scene::during): an emissive
// edge sweeping across the image during the exposure, moved by the object or by the camera,
// gives each pixel the fraction of the exposure its centre ray sees the emitter — the
// box-filtered step — within the sampler's bound; the ground truth is the middle of the
// exposure; a still scene draws no time and renders as before.

#include "sim/scene.h"
#include "tests/support/scene_loading.h"
#include "tests/support/skinned_quad.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace depthsim::sensors {
namespace {

constexpr int kWidth = 64, kHeight = 8;
constexpr int kSamples = 64;

// A camera whose axes are the world's (up -y: image y down is world +y), 64 x 8 px,
// fx = 100, the point filter (only time varies between a pixel's samples), emission only.
std::string camera(const std::string& extra) {
    return R"({"name": "cam", "type": "camera", "width": 64, "height": 8,
        "intrinsics": {"fx": 100, "fy": 100, "cx": 31.5, "cy": 3.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, -1, 0]},
        "exposure_s": 0.01,
        "render": {"samples_per_pixel": 64, "max_bounces": 0, "pixel_filter": "point"})" +
           extra + "}";
}

// An emitter of 1 W/(m^2 sr) filling x >= 0 at z = 2 (its left edge on the optical axis at
// t = 0), with `motion` keys.
std::string emitter(const std::string& motion) {
    return R"({"shape": "plane", "size_m": [10, 10], "name": "lamp",
        "transform": {"translation_m": [5, 0, 2]},
        "material": {"emission_w_m2_sr": 1, "base_color": [0, 0, 0]})" +
           motion + "}";
}

sim::Frame render(const std::string& objects, const std::string& camera_extra) {
    const testing::LoadedScene l = testing::load_scene(
        R"({"objects": [)" + objects + R"(], "sensors": [)" + camera(camera_extra) + "]}");
    FrameRequest request;
    request.seed = 11;
    return std::move(l.sensors.at(0)->capture(*l.scene, request).front().frame);
}

// The lamp's edge sweeps left 16 m/s x 0.01 s = 0.16 m at z = 2, 8 px: the centre ray of
// column u (at x_u = (u - 31.5) 0.02 m) sees the lamp once the edge -16 t has passed it,
// for the fraction 1 + x_u / 0.16 = (u - 23.5) / 8 of the exposure, clamped to [0, 1].
double expected_fraction(int u) { return std::clamp((u - 23.5) / 8.0, 0.0, 1.0); }

// 64 low-discrepancy times in [0, 1): a step's integral is off by at most the points'
// star discrepancy, ~1/N for a (0, m, 1)-net in each dimension; 2/N leaves room for the
// scrambling's randomised shift.
constexpr double kBound = 2.0 / kSamples;

void expect_ramp(const sim::Frame& frame) {
    const auto r = frame.floats("R");
    for (int j = 0; j < kHeight; ++j) {
        for (int i = 0; i < kWidth; ++i) {
            ASSERT_NEAR(r[static_cast<std::size_t>(j) * kWidth + i], expected_fraction(i), kBound)
                << i << "," << j;
        }
    }
}

TEST(MotionBlur, AMovingEdgeIsTheBoxFilteredStep) {
    const sim::Frame frame = render(emitter(R"(, "motion": {"velocity_m_s": [-16, 0, 0]})"), "");
    expect_ramp(frame);
    // Blurred: the ramp has intermediate values, not a hard edge.
    EXPECT_NEAR(frame.floats("R")[3 * kWidth + 28], 0.5625, kBound);
}

TEST(MotionBlur, ACameraMovingTheOtherWayGivesTheSameBlur) {
    // The camera moving right at 16 m/s sees the still lamp recede to the left exactly as
    // the moving lamp: the same ramp.
    expect_ramp(render(emitter(""), R"(, "motion": {"velocity_m_s": [16, 0, 0]})"));
}

TEST(MotionBlur, GroundTruthIsTheExposuresMiddle) {
    // At mid-exposure (5 ms) the edge is 0.08 m left of the axis: column u sees the lamp
    // exactly when (u - 31.5) 0.02 >= -0.08, u >= 27.5.
    const sim::Frame frame = render(emitter(R"(, "motion": {"velocity_m_s": [-16, 0, 0]})"), "");
    const auto instance = frame.uints("instance");
    for (int i = 0; i < kWidth; ++i) EXPECT_EQ(instance[3 * kWidth + i], i >= 28 ? 1u : 0u) << i;
    EXPECT_DOUBLE_EQ(frame.metadata()["time"]["exposure_mid_s"].get<double>(), 0.005);
    EXPECT_DOUBLE_EQ(frame.metadata()["time"]["exposure_end_s"].get<double>(), 0.01);
}

TEST(MotionBlur, TheMaskMarksPixelsWhoseCentreSawTheEdgePass) {
    // The edge crosses the centre of column u during the exposure exactly where the lamp's
    // share (u - 23.5) / 8 is strictly between 0 and 1: columns 24..31; the 9 sampled times
    // include the exposure's start and end, so each crossing is caught.
    const sim::Frame frame = render(emitter(R"(, "motion": {"velocity_m_s": [-16, 0, 0]})"),
                                    R"(, "motion_blur_mask": true)");
    const auto mask = frame.floats("mask.motion_blur");
    for (int j = 0; j < kHeight; ++j) {
        for (int i = 0; i < kWidth; ++i) {
            EXPECT_EQ(mask[j * kWidth + i], i >= 24 && i <= 31 ? 1.0f : 0.0f) << i << "," << j;
        }
    }
    // A still scene: nothing is blurred.
    const sim::Frame still = render(emitter(""), R"(, "motion_blur_mask": true)");
    for (float m : still.floats("mask.motion_blur")) ASSERT_EQ(m, 0.0f);
}

TEST(MotionBlur, AStillSceneRendersAHardEdge) {
    const sim::Frame frame = render(emitter(""), "");
    const auto r = frame.floats("R");
    for (int i = 0; i < kWidth; ++i) EXPECT_EQ(r[3 * kWidth + i], i >= 32 ? 1.0f : 0.0f) << i;
}

TEST(MotionBlur, ADeformingMeshIsHitWhereItsInterpolatedPoseIsAtTheRaysTime) {
    // A skinned quad receding along z at 0.5 m/s from z = 4: over [0, 1] s its vertices move
    // linearly, so the 17 time steps Embree interpolates are exact and a ray down the axis at
    // any time meets it at 4 + 0.5 t; the completion interpolates the same steps.
    const testing::ScratchDir dir;
    const auto gltf = testing::write_skinned_quad(dir, sim::Vec3d(0, 0, 4), sim::Vec3d(0, 0, 0.5));
    const testing::LoadedScene l = testing::load_scene(
        R"({"assets": [{"gltf": ")" + gltf.string() +
        R"(", "gltf_animation": {"name": "slide", "loop": false}}], "sensors": [)" + camera("") +
        "]}");
    ASSERT_TRUE(l.scene->deforms(0));
    const auto during = l.scene->during(0.0, 1.0);
    for (double t : {0.0, 0.03, 0.5, 0.77, 1.0}) {
        const sim::Ray ray(sim::Vec3d(0.3, -0.2, 0), sim::Vec3d(0, 0, 1), 0.0, sim::kInf, t);
        const auto hit = during->intersect(ray);
        ASSERT_TRUE(hit) << t;
        // Vertices stored in float (4.5 m to 3e-7 m) and blended in double: 1e-6 m.
        EXPECT_NEAR(hit->t, 4.0 + 0.5 * t, 1e-6) << t;
        EXPECT_NEAR(l.scene->posed(t)->intersect(ray)->t, 4.0 + 0.5 * t, 1e-6) << t;
    }
}

}  // namespace
}  // namespace depthsim::sensors
