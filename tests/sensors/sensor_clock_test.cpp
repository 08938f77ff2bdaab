// Sensor clocks (sensors/sensor_clock.h): trigger times, the jitter's determinism and
// spread, and the "clock" block's bad input.

#include "sensors/sensor_clock.h"

#include "sensors/registry.h"
#include "sim/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace depthsim::sensors {
namespace {

using ::testing::HasSubstr;

SensorClock read(const std::string& clock) {
    return read_sensor_clock(
        sim::Params::root(nlohmann::json::parse(R"({"clock": )" + clock + "}"), "s.json"));
}

TEST(SensorClock, FramesAreTriggeredAtOffsetPlusFrameOverRate) {
    const SensorClock scene;
    EXPECT_TRUE(scene.is_scene_clock());
    EXPECT_DOUBLE_EQ(scene.frame_time_s(3, 30.0, 1, 0), 0.1);
    const SensorClock own = read(R"({"rate_hz": 20, "time_offset_s": 0.01})");
    EXPECT_FALSE(own.is_scene_clock());
    EXPECT_DOUBLE_EQ(own.frame_time_s(0, 30.0, 1, 0), 0.01);
    EXPECT_DOUBLE_EQ(own.frame_time_s(2, 30.0, 1, 0), 0.11);
    EXPECT_DOUBLE_EQ(read(R"({"time_offset_s": -0.5})").frame_time_s(1, 10.0, 1, 0), -0.4);
}

TEST(SensorClock, JitterIsAPureFunctionOfSeedSensorAndFrameWithItsSigma) {
    const SensorClock clock = read(R"({"rate_hz": 10, "trigger_jitter_s": 1e-3})");
    EXPECT_EQ(clock.frame_time_s(5, 30.0, 7, 2), clock.frame_time_s(5, 30.0, 7, 2));
    EXPECT_NE(clock.frame_time_s(5, 30.0, 7, 2), clock.frame_time_s(5, 30.0, 8, 2));
    EXPECT_NE(clock.frame_time_s(5, 30.0, 7, 2), clock.frame_time_s(5, 30.0, 7, 3));
    // Over 4000 frames the jitter's mean is 0 and its deviation 1 ms: the sample mean's
    // standard error is 1e-3 / sqrt(4000) = 1.6e-5 (5 sigma: 8e-5), the sample deviation's
    // relative error 1 / sqrt(2 * 4000) = 1.1 % (5 sigma: 5.6 %).
    constexpr int kFrames = 4000;
    double sum = 0.0, sum2 = 0.0;
    for (int f = 0; f < kFrames; ++f) {
        const double jitter = clock.frame_time_s(f, 30.0, 7, 2) - f / 10.0;
        sum += jitter;
        sum2 += jitter * jitter;
    }
    const double mean = sum / kFrames;
    EXPECT_NEAR(mean, 0.0, 8e-5);
    EXPECT_NEAR(std::sqrt(sum2 / kFrames - mean * mean), 1e-3, 5.6e-5);
}

TEST(SensorClock, BadClocksAreRefusedWithTheirPath) {
    const auto error = [](const std::string& clock) {
        try {
            read(clock);
        } catch (const sim::ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_THAT(error(R"({"rate_hz": 0})"), HasSubstr("s.json: /clock/rate_hz: must be > 0"));
    EXPECT_THAT(error(R"({"trigger_jitter_s": -1})"),
                HasSubstr("/clock/trigger_jitter_s: must be >= 0"));
    EXPECT_THAT(error(R"({"rate": 3})"), HasSubstr("/clock/rate: unknown key"));
    EXPECT_THAT(error(R"(3)"), HasSubstr("/clock"));
}

TEST(SensorClock, EverySensorTypeTakesAClock) {
    const auto built = make_sensor(sim::Params::root(nlohmann::json::parse(R"({
        "name": "c", "type": "camera", "width": 4, "height": 4,
        "intrinsics": {"fx": 2, "fy": 2, "cx": 1.5, "cy": 1.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
        "clock": {"rate_hz": 12.5}})"),
                                                     "s.json"));
    ASSERT_TRUE(built->clock().rate_hz);
    EXPECT_EQ(*built->clock().rate_hz, 12.5);
}

}  // namespace
}  // namespace depthsim::sensors
