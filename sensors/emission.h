#pragma once
// Light a sensor emits into the scene, which the other sensors of the scene see: a ToF
// camera's modulated (or pulsed) illuminator, a structured-light projector.
//
// An emitting sensor describes its emission once (Sensor::emission()): its lights as
// functions of time (placed by the sensor's pose then), the windows of each of its frames
// during which one of them is on, relative to the frame's trigger time, and the frames it
// emits on at all (time multiplexing: "on_frames"). The EmissionSet of a scene places every
// emitting sensor's windows on the scene clock through that sensor's own clock (rate,
// offset, trigger jitter), so that a receiver can ask which foreign light was on during
// its exposure, at what modulation, whatever frames of which sensors a run renders.

#include "sensors/sensor_clock.h"
#include "sim/math.h"
#include "sim/params.h"
#include "sim/scene_desc.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace depthsim::sensors {

/// An interval during which one light of an emitter is on, and its modulation then.
struct EmissionWindow {
    double start_s = 0.0;
    double end_s = 0.0;
    std::size_t light = 0;      // index into the emitter's lights
    double frequency_hz = 0.0;  // sinusoidal intensity modulation; 0: unmodulated
    double phase_rad = 0.0;     // the modulation's phase at scene time 0
    /// A pulse train (a pulsed ToF emitter): one pulse every pulse_period_s from
    /// pulse_origin_s (relative to the frame's trigger in SensorEmission::frame_windows,
    /// scene time in EmissionSet::windows); the light is given at its mean power, its peak
    /// is peak_over_mean times that. 0: not pulsed.
    double pulse_period_s = 0.0;
    double pulse_origin_s = 0.0;
    double peak_over_mean = 1.0;
};

/// Which of its frames a sensor emits on: frame n when n >= first and (n - first) is a
/// multiple of every ("on_frames": {"every": 2, "first": 1}: the odd frames).
struct FrameSelection {
    std::int64_t every = 1;
    std::int64_t first = 0;
    bool selects(std::int64_t frame) const {
        return frame >= first && (frame - first) % every == 0;
    }
    nlohmann::json to_json() const { return {{"every", every}, {"first", first}}; }
};

/// Reads an optional "on_frames" block of `block` (every >= 1, first >= 0).
FrameSelection read_frame_selection(const sim::Params& block);

/// What one sensor emits.
struct SensorEmission {
    /// Its light `light` at scene time t, at the power it has while on (the sensor's pose at
    /// t places it).
    std::function<sim::Light(std::size_t light, double time_s)> light_at;
    /// The windows of one frame, relative to the frame's trigger time (start_s >= 0).
    std::vector<EmissionWindow> frame_windows;
    FrameSelection on_frames;
};

/// Every emitting sensor of a scene, on the scene clock.
class EmissionSet {
  public:
    struct Emitter {
        std::uint32_t sensor_index = 0;  // in the scene's sensor list
        SensorEmission emission;
        SensorClock clock;
    };
    EmissionSet() = default;
    EmissionSet(std::vector<Emitter> emitters, double scene_rate_hz, std::uint64_t seed);

    std::size_t size() const { return m_emitters.size(); }
    const Emitter& emitter(std::size_t e) const { return m_emitters[e]; }
    /// Emitter `e`'s windows that overlap [t0, t1], clipped to it, in time order. Frames
    /// before frame 0 never emit. A trigger jittered by more than 8 standard deviations
    /// (probability 1e-15) can be missed.
    std::vector<EmissionWindow> windows(std::size_t e, double t0, double t1) const;
    /// The emitters of sensors other than `self` with a window overlapping [t0, t1].
    std::vector<std::size_t> others_on(std::uint32_t self, double t0, double t1) const;

  private:
    std::vector<Emitter> m_emitters;
    double m_rate_hz = 30.0;
    std::uint64_t m_seed = 0;
};

/// The foreign lights on during [t0, t1] for sensor `self`, each weighted by the fraction
/// of [t0, t1] it is on (its power scaled by it) and placed at the middle of its windows
/// there: what an integrating camera sees of the other sensors' emitters. Empty without
/// a set.
std::vector<sim::Light> foreign_lights(const EmissionSet* set, std::uint32_t self, double t0,
                                       double t1);

}  // namespace depthsim::sensors
