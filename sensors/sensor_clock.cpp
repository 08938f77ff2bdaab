#include "sensors/sensor_clock.h"

#include "sim/rng.h"

namespace depthsim::sensors {

double SensorClock::frame_time_s(std::int64_t frame, double scene_rate_hz, std::uint64_t seed,
                                 std::uint32_t sensor_index) const {
    double t = time_offset_s + static_cast<double>(frame) / rate(scene_rate_hz);
    if (trigger_jitter_s > 0.0) {
        sim::RandomSequence rng(seed, static_cast<std::uint32_t>(frame), sensor_index,
                                sim::RngPurpose::kClock, 0, 0);
        t += trigger_jitter_s * rng.normal();
    }
    return t;
}

SensorClock read_sensor_clock(const sim::Params& sensor_block) {
    SensorClock clock;
    const auto block = sensor_block.optional_object("clock");
    if (!block) return clock;
    clock.rate_hz = block->optional_number("rate_hz", sim::Range::positive());
    clock.time_offset_s = block->number("time_offset_s", 0.0, sim::Range::any());
    clock.trigger_jitter_s = block->number("trigger_jitter_s", 0.0, sim::Range::non_negative());
    block->finish();
    return clock;
}

}  // namespace depthsim::sensors
