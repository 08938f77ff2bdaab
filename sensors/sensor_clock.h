#pragma once
// A sensor's clock: when its frames are taken on the scene clock.
//
//   "clock": {"rate_hz": 20, "time_offset_s": 0.01, "trigger_jitter_s": 1e-4}
//
// Frame f of a sensor is triggered at time_offset_s + f / rate_hz (+ jitter), with rate_hz
// the scene's frames.rate_hz unless the clock gives its own. The jitter is a Gaussian of
// standard deviation trigger_jitter_s, drawn from (seed, sensor, frame): the same frame
// gets the same time on every run, thread count and shard. Each sensor numbers its own
// frames; its folder holds them.

#include "sim/params.h"

#include <cstdint>
#include <optional>

namespace depthsim::sensors {

struct SensorClock {
    std::optional<double> rate_hz;  // none: the scene's frames.rate_hz
    double time_offset_s = 0.0;
    double trigger_jitter_s = 0.0;

    /// True when the clock is the scene's: no rate, offset or jitter of its own.
    bool is_scene_clock() const {
        return !rate_hz && time_offset_s == 0.0 && trigger_jitter_s == 0.0;
    }
    /// The rate in force with a scene rate of `scene_rate_hz`.
    double rate(double scene_rate_hz) const { return rate_hz ? *rate_hz : scene_rate_hz; }
    /// The trigger time of frame `frame` (s).
    double frame_time_s(std::int64_t frame, double scene_rate_hz, std::uint64_t seed,
                        std::uint32_t sensor_index) const;
};

/// Reads the optional "clock" block of a sensor block (rate_hz > 0, time_offset_s any
/// finite number, trigger_jitter_s >= 0). Throws ConfigError.
SensorClock read_sensor_clock(const sim::Params& sensor_block);

}  // namespace depthsim::sensors
