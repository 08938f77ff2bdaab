#pragma once
// The sensor interface. A sensor turns a scene into frames of raw measurements
// plus ground truth. Built once from its scene-file block by make_sensor()
// (sensors/registry.h); capture() is const and may run on many threads.

#include "sensors/capture_timing.h"
#include "sensors/emission.h"
#include "sensors/memory_estimate.h"
#include "sensors/sensor_clock.h"
#include "sim/frame.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace depthsim::sim {
class Scene;
}

namespace depthsim::sensors {

/// Which frame to render, and the randomness key for it.
struct FrameRequest {
    std::int64_t frame = 0;              // frame index (file names use it)
    double time_s = 0.0;                 // scene time of the frame; the scene is posed at it
    double frame_period_s = 1.0 / 30.0;  // time to the next frame (flow ground truth)
    std::uint64_t seed = 0;              // the scene's seed (or --seed)
    std::uint32_t sensor_index = 0;      // position in the scene's sensor list (RNG stream)
    CaptureTiming* timing = nullptr;     // when set, capture() adds its phase times (--stats)
    /// The scene's emitting sensors (sensors/emission.h): a sensor sees those of the others
    /// that are on during its exposures. Null: it sees none.
    const EmissionSet* emissions = nullptr;
};

/// One image a sensor produces per frame. `view` names a sub-folder for sensors
/// with several views ("left", "right"); empty for a single view. `suffix` names
/// extra files of a frame ("_transient" gives <frame>_transient.exr); empty for
/// the frame itself.
struct SensorFrame {
    std::string view;
    sim::Frame frame;
    std::string suffix;
};

class Sensor {
  public:
    virtual ~Sensor() = default;
    /// The scene-file type, e.g. "camera".
    virtual std::string_view type_name() const = 0;
    /// The sensor's unique name from the scene file (output folder name).
    virtual const std::string& name() const = 0;
    /// What one capture() will allocate, from the configuration alone
    /// (sensors/memory_estimate.h); build_sensor() checks the same estimate against the
    /// memory limit before the sensor is built.
    virtual MemoryEstimate memory_estimate() const = 0;
    /// Renders one frame; throws sim::Error on failure. Thread-safe.
    virtual std::vector<SensorFrame> capture(const sim::Scene& scene,
                                             const FrameRequest& request) const = 0;
    /// Writes files of a captured frame that are not frames (e.g. a dataset layout such
    /// as the stereo rig's Middlebury export) under `sensor_dir` (OUT/<name>), each set
    /// all or none; returns the paths written. Throws IoError. Most sensors write none.
    virtual std::vector<std::filesystem::path> write_exports(
        const std::vector<SensorFrame>& /*frames*/, const std::filesystem::path& /*sensor_dir*/,
        std::int64_t /*frame*/) const {
        return {};
    }

    /// What the sensor emits that the other sensors of the scene see (sensors/emission.h),
    /// or nothing. Most sensors emit nothing.
    virtual std::optional<SensorEmission> emission() const { return std::nullopt; }
    /// When the sensor's frames are taken (its block's "clock"; make_sensor() sets it).
    const SensorClock& clock() const { return m_clock; }
    void set_clock(const SensorClock& clock) { m_clock = clock; }

  private:
    SensorClock m_clock;
};

/// What the emitting ones of a scene's `sensors` (in scene order: their index is the
/// sensor_index of their requests) emit, on the scene clock of `scene_rate_hz`.
inline EmissionSet gather_emissions(std::span<const std::unique_ptr<Sensor>> sensors,
                                    double scene_rate_hz, std::uint64_t seed) {
    std::vector<EmissionSet::Emitter> emitters;
    for (std::size_t s = 0; s < sensors.size(); ++s) {
        if (auto emission = sensors[s]->emission()) {
            emitters.push_back(
                {static_cast<std::uint32_t>(s), std::move(*emission), sensors[s]->clock()});
        }
    }
    return EmissionSet(std::move(emitters), scene_rate_hz, seed);
}

}  // namespace depthsim::sensors
