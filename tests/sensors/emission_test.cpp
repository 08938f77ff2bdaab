// The emission windows of sensors on their own clocks (sensors/emission.h): each frame's
// windows placed at that sensor's trigger times, on the frames it is on, clipped to the
// interval asked about; and the foreign lights a receiver integrates, weighted by the time
// they are on.

#include "sensors/emission.h"

#include <gtest/gtest.h>

namespace depthsim::sensors {
namespace {

EmissionSet::Emitter emitter(std::uint32_t index, double rate_hz, double offset_s,
                             FrameSelection on = {}) {
    EmissionSet::Emitter e;
    e.sensor_index = index;
    e.clock.rate_hz = rate_hz;
    e.clock.time_offset_s = offset_s;
    e.emission.frame_windows = {{0.0, 1e-3, 0, 20e6, 0.0}, {2e-3, 3e-3, 0, 30e6, 0.0}};
    e.emission.on_frames = on;
    e.emission.light_at = [](std::size_t, double t) -> sim::Light {
        sim::PointLight l;
        l.position_m = sim::Vec3d(t, 0, 0);
        l.power_w = sim::Spectrum::Constant(10.0);
        return l;
    };
    return e;
}

TEST(Emission, WindowsFollowTheEmittersOwnClock) {
    // 20 Hz from 0.01 s: triggers at 0.01, 0.06, 0.11, 0.16 s inside [0, 0.2).
    const EmissionSet set({emitter(1, 20.0, 0.01)}, 30.0, 7);
    const auto w = set.windows(0, 0.0, 0.2);
    ASSERT_EQ(w.size(), 8u);
    EXPECT_DOUBLE_EQ(w[0].start_s, 0.01);
    EXPECT_DOUBLE_EQ(w[1].start_s, 0.012);
    EXPECT_DOUBLE_EQ(w[1].frequency_hz, 30e6);
    EXPECT_DOUBLE_EQ(w[6].start_s, 0.16);
    // Clipped to the interval: [0.0105, 0.0125) holds the end of one and the start of the next.
    const auto clipped = set.windows(0, 0.0105, 0.0125);
    ASSERT_EQ(clipped.size(), 2u);
    EXPECT_DOUBLE_EQ(clipped[0].start_s, 0.0105);
    EXPECT_DOUBLE_EQ(clipped[0].end_s, 0.011);
    EXPECT_DOUBLE_EQ(clipped[1].end_s, 0.0125);
    // Nothing before frame 0.
    EXPECT_TRUE(set.windows(0, -1.0, 0.009).empty());
}

TEST(Emission, OnFramesSelectsEveryNthFrame) {
    const EmissionSet set({emitter(1, 20.0, 0.0, {2, 1})}, 30.0, 7);
    const auto w = set.windows(0, 0.0, 0.2);  // frames 1 and 3 (0.05 and 0.15 s)
    ASSERT_EQ(w.size(), 4u);
    EXPECT_DOUBLE_EQ(w[0].start_s, 0.05);
    EXPECT_DOUBLE_EQ(w[2].start_s, 0.15);
}

TEST(Emission, ForeignLightsAreWeightedByTheirTimeOnAndSkipTheReceiver) {
    const EmissionSet set({emitter(1, 20.0, 0.0), emitter(2, 20.0, 0.0)}, 30.0, 7);
    // Receiver 1 sees emitter 2 only; over [0, 0.01) it is on for 2 ms of 10.
    const auto lights = foreign_lights(&set, 1, 0.0, 0.01);
    ASSERT_EQ(lights.size(), 1u);
    const auto& l = std::get<sim::PointLight>(lights[0]);
    EXPECT_DOUBLE_EQ(l.power_w[0], 10.0 * 0.2);
    // Placed at the middle of its on-time: (0.5 ms + 2.5 ms) / 2.
    EXPECT_DOUBLE_EQ(l.position_m.x(), 1.5e-3);
    EXPECT_EQ(set.others_on(1, 0.0, 0.01), std::vector<std::size_t>{1});
    EXPECT_TRUE(foreign_lights(nullptr, 1, 0.0, 0.01).empty());
}

}  // namespace
}  // namespace depthsim::sensors
