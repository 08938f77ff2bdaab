// Every sensor type times the phases of its capture when asked (FrameRequest::timing, for
// `depthsim render --stats`), and timing changes no output byte.

#include "sensors/capture_timing.h"

#include "sim/trace_clock.h"
#include "tests/support/frame_bytes.h"
#include "tests/support/scene_loading.h"

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

namespace depthsim::sensors {
namespace {

// A small camera block of `type`, 16 x 12 px, looking at the plane, with `extra` keys.
std::string sensor_block(const std::string& name, const std::string& type,
                         const std::string& extra = "") {
    return R"({"name": ")" + name + R"(", "type": ")" + type + R"(", "width": 16, "height": 12,
        "intrinsics": {"fx": 20, "fy": 20, "cx": 7.5, "cy": 5.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
        "render": {"samples_per_pixel": 1, "max_bounces": 1})" +
           (extra.empty() ? "" : ", " + extra) + "}";
}

// One sensor of every type (and both pulsed modes) before a lit plane at 3 m.
std::string every_sensor_scene() {
    return R"({"seed": 5,
      "objects": [{"shape": "plane", "size_m": [40, 40], "transform": {"translation_m": [0, 0, 3]}}],
      "lights": [{"type": "point", "position_m": [0, 1, 0], "power_w": 10}],
      "sensors": [)" +
           sensor_block("cam", "camera") + ", " +
           sensor_block("rig", "stereo", R"("baseline_m": 0.1)") + ", " +
           sensor_block("cw", "tof_cw") + ", " +
           sensor_block("gated", "tof_pulsed", R"("mode": "gated")") + ", " +
           sensor_block("spad", "tof_pulsed", R"("mode": "direct", "bins": 32)") + ", " +
           sensor_block("sl", "structured_light",
                        R"("projector": {"width": 16, "height": 12, "intrinsics": {"hfov_deg": 50},
                           "baseline_m": 0.1})") +
           "]}";
}

TEST(CaptureTiming, EverySensorTimesItsPhasesAndTracingWithoutChangingItsFrames) {
    const testing::LoadedScene l = testing::load_scene(every_sensor_scene());
    sim::TraceClock clock;
    l.scene->set_trace_clock(&clock);
    ASSERT_EQ(l.sensors.size(), 6u);
    for (std::size_t s = 0; s < l.sensors.size(); ++s) {
        const Sensor& sensor = *l.sensors[s];
        SCOPED_TRACE(sensor.name());
        FrameRequest request;
        request.seed = l.seed;
        request.sensor_index = static_cast<std::uint32_t>(s);
        const std::vector<SensorFrame> plain = sensor.capture(*l.scene, request);
        CaptureTiming timing;
        timing.trace = &clock;
        request.timing = &timing;
        const std::vector<SensorFrame> timed = sensor.capture(*l.scene, request);

        ASSERT_EQ(plain.size(), timed.size());
        for (std::size_t v = 0; v < plain.size(); ++v) {
            testing::expect_same_bytes(plain[v].frame, timed[v].frame);
        }
        // Every sensor renders, models its pixels and traces its ground truth; a clock's
        // time can only be checked for being there, not for its value.
        for (CapturePhase phase :
             {CapturePhase::kRender, CapturePhase::kGroundTruth, CapturePhase::kSensorModel}) {
            EXPECT_GT(timing[phase].wall_s, 0.0) << static_cast<int>(phase);
        }
        EXPECT_GT(timing[CapturePhase::kRender].trace_thread_s, 0.0);
        EXPECT_GT(timing[CapturePhase::kGroundTruth].trace_thread_s, 0.0);
    }
}

TEST(CaptureTiming, RepeatedPhasesAddUpAndCountOnlyTheTracingInside) {
    sim::TraceClock clock;
    CaptureTiming timing;
    timing.trace = &clock;
    {
        const PhaseTimer t(&timing, CapturePhase::kSensorModel);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const double first = timing[CapturePhase::kSensorModel].wall_s;
    EXPECT_GT(first, 0.0);
    clock.add(1000);  // tracing between the phases
    {
        const PhaseTimer t(&timing, CapturePhase::kSensorModel);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    EXPECT_GT(timing[CapturePhase::kSensorModel].wall_s, first);
    EXPECT_EQ(timing[CapturePhase::kSensorModel].trace_thread_s, 0.0);
    {
        const PhaseTimer t(&timing, CapturePhase::kRender);
        clock.add(1000);  // tracing inside
    }
    EXPECT_GT(timing[CapturePhase::kRender].trace_thread_s, 0.0);
    EXPECT_EQ(timing[CapturePhase::kGroundTruth].wall_s, 0.0);
}

}  // namespace
}  // namespace depthsim::sensors
