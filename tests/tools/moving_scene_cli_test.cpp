// `depthsim render` of a moving scene as a user runs it: an object with keyframes and a
// camera with motion give frames at their own times (the sphere's ground truth where its
// keyframes put it, the sidecar's pose at the frame's time), flow channels in the EXR,
// and the same bytes on 1 and 2 threads.

#include "sim/exr_io.h"
#include "sim/flow_io.h"
#include "sim/png_io.h"
#include "tests/support/skinned_quad.h"
#include "tests/support/test_support.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;

// A sphere passing in front of a wall, from keyframes, watched by a camera sliding up at
// 1 m/s; 10 frames a second.
const char* kScene = R"({
  "seed": 2,
  "frames": {"count": 3, "rate_hz": 10},
  "objects": [
    {"shape": "plane", "size_m": [20, 20], "transform": {"translation_m": [0, 0, 4]}},
    {"shape": "sphere", "radius_m": 0.3, "name": "ball",
     "animation": {"keyframes": [{"time_s": 0, "translation_m": [0, 0, 3]},
                                 {"time_s": 0.2, "translation_m": [0, 0, 2]}]}}],
  "lights": [{"type": "point", "position_m": [0, 1, 0], "power_w": 10}],
  "sensors": [
    {"name": "cam", "type": "camera", "width": 32, "height": 24,
     "intrinsics": {"fx": 30, "fy": 30, "cx": 15.5, "cy": 11.5},
     "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
     "motion": {"velocity_m_s": [0, 1, 0]}, "flow": true,
     "render": {"samples_per_pixel": 2}}]})";

TEST(MovingSceneCli, FramesShowTheSceneAtTheirOwnTimes) {
    const ScratchDir dir;
    const CommandResult r = render_into(dir, kScene);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (int f = 0; f < 3; ++f) {
        const fs::path exr = dir / "out/cam" / fmt::format("{:06d}.exr", f);
        const sim::Frame frame = sim::read_exr(exr);
        // Ground truth is of the exposure's middle, t_m = f / 10 s + 5 ms: the ball's centre
        // is then at z = 3 - 5 t_m (held at 2 after the last keyframe) and the camera at
        // y = t_m. Pixel (15, 11), half a pixel off the axis, sees it: the ray from the camera's
        // centre along ((15.5 - 15) / 30, (11.5 - 11) / 30, 1) in the world (the camera's
        // x and y are the world's -x and -y) meets the sphere at the nearer root s of
        // |o + s d - c|^2 = r^2.
        const double t = f / 10.0;
        const double t_m = t + 0.005;
        const Eigen::Vector3d o(0.0, t_m, 0.0), c(0.0, 0.0, 3.0 - 5.0 * std::min(t_m, 0.2));
        const Eigen::Vector3d d = Eigen::Vector3d(0.5 / 30.0, 0.5 / 30.0, 1.0).normalized();
        const double b = d.dot(o - c);
        const double s = -b - std::sqrt(b * b - ((o - c).squaredNorm() - 0.09));
        // float32 rounding of a ~2.5 m range: 1.5e-7 m; 1e-5 m leaves room for the
        // sphere's double-precision intersection and the ray's rounding.
        EXPECT_NEAR(frame.floats("range")[11 * 32 + 15], s, 1e-5) << f;
        for (const char* name : {"flow.u", "flow.v", "flow.valid", "flow_back.u", "flow_back.v",
                                 "flow_back.valid", "sflow.X", "sflow.Y", "sflow.Z"}) {
            EXPECT_NE(frame.find(name), nullptr) << name;
        }
        // The wall is still: its scene flow is 0 although the camera moves.
        EXPECT_EQ(frame.floats("sflow.Y")[0], 0.0f);
        // ...and its image moves down by fx * 0.1 m / 4 m = 0.75 px a frame as the camera
        // rises (image y points down).
        EXPECT_NEAR(frame.floats("flow.v")[0], 0.75, 1e-4);
        const auto sidecar =
            nlohmann::json::parse(read_file(dir / "out/cam" / fmt::format("{:06d}.json", f)));
        // Ground truth is of the exposure's middle (0.01 s exposures): the camera is there.
        EXPECT_DOUBLE_EQ(sidecar["world_from_camera"][1][3].get<double>(), t + 0.005);
        EXPECT_DOUBLE_EQ(sidecar["time_s"].get<double>(), t);
        EXPECT_DOUBLE_EQ(sidecar["time"]["exposure_mid_s"].get<double>(), t + 0.005);
    }
}

TEST(MovingSceneCli, FlowIsExportedAsFloAndKittiPng) {
    const ScratchDir dir;
    const CommandResult r = render_into(dir, kScene);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const sim::Frame frame = sim::read_exr(dir / "out/cam/000001.exr");
    const sim::FlowField flo = sim::read_flo(dir / "out/cam/flow/000001.flo");
    const sim::FlowField back = sim::read_flo(dir / "out/cam/flow/000001_back.flo");
    ASSERT_EQ(flo.width, 32);
    ASSERT_EQ(flo.height, 24);
    const sim::ImageF noc = sim::read_image(dir / "out/cam/flow/000001_kitti_noc.png");
    const sim::ImageF occ = sim::read_image(dir / "out/cam/flow/000001_kitti_occ.png");
    ASSERT_EQ(noc.channels, 3);
    EXPECT_EQ(noc.bits, 16);
    for (std::size_t i = 0; i < frame.pixel_count(); ++i) {
        const float u = frame.floats("flow.u")[i], v = frame.floats("flow.v")[i];
        EXPECT_EQ(flo.u[i], u) << i;
        EXPECT_EQ(flo.v[i], v) << i;
        EXPECT_EQ(back.u[i], frame.floats("flow_back.u")[i]) << i;
        // KITTI: 64 u + 2^15 rounded, the valid bit from flow.valid (noc) or known flow (occ).
        EXPECT_EQ(noc.pixels[3 * i + 2], frame.floats("flow.valid")[i]) << i;
        EXPECT_EQ(occ.pixels[3 * i + 2], 1.0f) << i;  // every pixel sees the wall or the ball
        EXPECT_NEAR((occ.pixels[3 * i] - 32768.0) / 64.0, u, 0.5 / 64.0) << i;
        EXPECT_NEAR((occ.pixels[3 * i + 1] - 32768.0) / 64.0, v, 0.5 / 64.0) << i;
    }
}

// Two cameras on their own clocks: 30 Hz, and 20 Hz from 10 ms, before the moving ball.
std::string clocked_scene(const std::string& second_clock) {
    std::string scene = kScene;
    const std::string cam = R"({"name": "cam", "type": "camera", "width": 32, "height": 24,
     "intrinsics": {"fx": 30, "fy": 30, "cx": 15.5, "cy": 11.5},
     "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
     "image": false)";
    const std::size_t at = scene.find(R"("sensors": [)");
    return scene.substr(0, at) + R"("sensors": [)" + cam + R"(, "clock": {"rate_hz": 30}}, )" +
           cam.substr(0, cam.find("\"cam\"")) + R"("cam20")" + cam.substr(cam.find("\"cam\"") + 5) +
           R"(, "clock": )" + second_clock + "}]}";
}

TEST(MovingSceneCli, SensorsOnTheirOwnClocksGetTheirOwnFramesAndTimes) {
    const ScratchDir dir;
    const fs::path scene =
        dir.write("scene.json", clocked_scene(R"({"rate_hz": 20, "time_offset_s": 0.01})"));
    const CommandResult r = run_depthsim("render " + quoted(scene) + " --out " +
                                         quoted(dir / "out") + " --duration 0.1");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, ::testing::HasSubstr("rendered 5 capture(s) of 2 sensor(s)"));
    // 30 Hz: t = 0, 1/30, 2/30 (3/30 = 0.1 is not in [0, 0.1)); 20 Hz from 10 ms: 0.01,
    // 0.06 (0.11 is past the end).
    const auto time_of = [&](const std::string& sensor, int f) {
        const auto sidecar =
            nlohmann::json::parse(read_file(dir / "out" / sensor / fmt::format("{:06d}.json", f)));
        return sidecar["time_s"].get<double>();
    };
    EXPECT_DOUBLE_EQ(time_of("cam", 0), 0.0);
    EXPECT_DOUBLE_EQ(time_of("cam", 2), 2.0 / 30.0);
    EXPECT_FALSE(fs::exists(dir / "out/cam/000003.json"));
    EXPECT_DOUBLE_EQ(time_of("cam20", 0), 0.01);
    EXPECT_DOUBLE_EQ(time_of("cam20", 1), 0.06);
    EXPECT_FALSE(fs::exists(dir / "out/cam20/000002.json"));
    // Each frame shows the ball at its own time: the 20 Hz camera's frame 1 (t = 60 ms) is
    // not its 30 Hz neighbour's frame 2 (t = 67 ms).
    EXPECT_NE(read_file(dir / "out/cam20/000001.exr"), read_file(dir / "out/cam/000002.exr"));
}

TEST(MovingSceneCli, ClocksRefuseRealtimeAndDurationRefusesFrames) {
    const ScratchDir dir;
    const fs::path scene = dir.write("scene.json", clocked_scene(R"({"rate_hz": 20})"));
    const CommandResult realtime =
        run_depthsim("render " + quoted(scene) + " --out " + quoted(dir / "a") + " --realtime");
    EXPECT_NE(realtime.exit_code, 0);
    EXPECT_THAT(realtime.err, ::testing::HasSubstr("--realtime paces the scene's one clock"));
    EXPECT_FALSE(fs::exists(dir / "a"));
    const CommandResult both = run_depthsim("render " + quoted(scene) + " --out " +
                                            quoted(dir / "b") + " --duration 1 --frames 0:2");
    EXPECT_NE(both.exit_code, 0);
    EXPECT_THAT(both.err, ::testing::HasSubstr("--duration"));
    EXPECT_FALSE(fs::exists(dir / "b"));
    const CommandResult zero =
        run_depthsim("render " + quoted(scene) + " --out " + quoted(dir / "c") + " --duration 0");
    EXPECT_NE(zero.exit_code, 0);
    EXPECT_FALSE(fs::exists(dir / "c"));
    const CommandResult huge =
        run_depthsim("render " + quoted(scene) + " --out " + quoted(dir / "d") + " --duration 1e9");
    EXPECT_EQ(huge.exit_code, 2);
    EXPECT_THAT(huge.err,
                ::testing::HasSubstr("--duration 1e+09 s gives sensor \"cam\" about 3e+10 "
                                     "frames at 30 Hz; at most 100000000 frames"));
    EXPECT_FALSE(fs::exists(dir / "d"));
}

TEST(MovingSceneCli, SameBytesOnOneAndTwoThreads) {
    const ScratchDir dir;
    const fs::path scene = dir.write("scene.json", kScene);
    for (const char* threads : {"1", "2"}) {
        const CommandResult r =
            run_depthsim("render " + quoted(scene) + " --out " +
                         quoted(dir / (std::string("out") + threads)) + " --threads " + threads);
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    for (int f = 0; f < 3; ++f) {
        const std::string name = fmt::format("cam/{:06d}.exr", f);
        EXPECT_EQ(read_file(dir / "out1" / name), read_file(dir / "out2" / name)) << name;
    }
}

TEST(MovingSceneCli, EverythingThatMovesGivesTheSameBytesOnThreadsAndShards) {
    // A skinned mesh playing its animation, a rolling-shutter camera with flow and the
    // motion-blur mask, two CW ToF cameras seeing each other (one on every other frame),
    // and a structured-light sensor timing its patterns over a moving object: 1 and 2
    // threads, and frames 0:1 + 1:3 against 0:3, give the same bytes.
    const ScratchDir dir;
    const fs::path quad = write_skinned_quad(dir, sim::Vec3d(0, 0, 3), sim::Vec3d(0.3, 0, 0));
    const std::string scene = fmt::format(R"({{
  "seed": 5, "frames": {{"count": 3, "rate_hz": 10}},
  "assets": [{{"gltf": "{}", "gltf_animation": {{"name": "slide"}}}}],
  "objects": [{{"shape": "sphere", "radius_m": 0.2, "transform": {{"translation_m": [0, 0, 2]}},
               "motion": {{"velocity_m_s": [1, 0, 0]}}}}],
  "lights": [{{"type": "point", "position_m": [0, 1, 0], "power_w": 10}}],
  "sensors": [
    {{"name": "cam", "type": "camera", "width": 24, "height": 16,
     "intrinsics": {{"fx": 20, "fy": 20, "cx": 11.5, "cy": 7.5}},
     "pose": {{"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}}, "readout_s": 0.01,
     "flow": true, "motion_blur_mask": true, "render": {{"samples_per_pixel": 2}}}},
    {{"name": "tof_a", "type": "tof_cw", "width": 12, "height": 8,
     "intrinsics": {{"fx": 10, "fy": 10, "cx": 5.5, "cy": 3.5}},
     "pose": {{"position_m": [0.1, 0, 0], "look_at_m": [0.1, 0, 1]}},
     "render": {{"samples_per_pixel": 2}}}},
    {{"name": "tof_b", "type": "tof_cw", "width": 12, "height": 8,
     "intrinsics": {{"fx": 10, "fy": 10, "cx": 5.5, "cy": 3.5}},
     "pose": {{"position_m": [-0.1, 0, 0], "look_at_m": [-0.1, 0, 1]}},
     "modulation_hz": 21e6, "emitter": {{"on_frames": {{"every": 2}}}},
     "render": {{"samples_per_pixel": 2}}}},
    {{"name": "sl", "type": "structured_light", "width": 16, "height": 12,
     "intrinsics": {{"fx": 14, "fy": 14, "cx": 7.5, "cy": 5.5}},
     "pose": {{"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}},
     "projector": {{"width": 16, "height": 12, "intrinsics": {{"hfov_deg": 60}}}},
     "patterns": [{{"type": "gray_code", "axes": "columns"}}], "pattern_period_s": 0.012,
     "render": {{"samples_per_pixel": 2}}}}]}})",
                                          quad.generic_string());
    const fs::path file = dir.write("scene.json", scene);
    const auto run = [&](const std::string& out, const std::string& extra) {
        const CommandResult r =
            run_depthsim("render " + quoted(file) + " --out " + quoted(dir / out) + " " + extra);
        ASSERT_EQ(r.exit_code, 0) << r.err;
    };
    run("t1", "--threads 1");
    run("t2", "--threads 2");
    run("s", "--threads 2 --frames 0:1");
    run("s", "--threads 2 --frames 1:3");
    for (const char* sensor : {"cam", "tof_a", "tof_b", "sl"}) {
        for (int f = 0; f < 3; ++f) {
            const std::string name = fmt::format("{}/{:06d}.exr", sensor, f);
            const std::string one = read_file(dir / "t1" / name);
            EXPECT_EQ(one, read_file(dir / "t2" / name)) << name;
            EXPECT_EQ(one, read_file(dir / "s" / name)) << name << " sharded";
        }
    }
}

}  // namespace
}  // namespace depthsim::testing
