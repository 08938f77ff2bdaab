#pragma once
// The illuminator a ToF sensor carries: a point emitter in the NIR band, beside the
// lens, whose beam follows the optical axis. Keys of a sensor's "emitter" block:
//
// | key           | type   | unit | default | meaning                                     |
// |---------------|--------|------|---------|---------------------------------------------|
// | power_w       | number | W    | 1       | > 0, mean optical power                     |
// | wavelength_nm | number | nm   | 850     | [700, 1700]                                 |
// | offset_m      | vec3   | m    | 0 0 0   | position in the camera frame (a baseline)   |
// | fov_deg       | number | deg  | 120     | full angle of the illumination cone, with a |
// |               |        |      |         | soft edge over its outer 10%                |
// | profile       | object |      |         | instead of fov_deg: a point light's profile |
// |               |        |      |         | ({"type": "cosine", "exponent": n} or       |
// |               |        |      |         | "table"), axis = the optical axis           |
// | modulation_   | number | deg  | 0       | tof_cw only: the phase of the modulation at |
// | phase_deg     |        |      |         | scene time 0 (a free-running oscillator)    |
// | on_frames     | object |      | all     | {"every": n, "first": k}: the frames the    |
// |               |        |      |         | emitter is on (time multiplexing)           |
// | seen_by_      | bool   |      | true    | other sensors of the scene see its light    |
// | other_sensors |        |      |         |                                             |

#include "sensors/emission.h"
#include "sim/math.h"
#include "sim/params.h"
#include "sim/scene_desc.h"

#include <nlohmann/json.hpp>

#include <optional>

namespace depthsim::sensors {

struct TofEmitter {
    double power_w = 1.0;
    double wavelength_nm = 850.0;
    sim::Vec3d offset_m{0.0, 0.0, 0.0};  // camera frame
    sim::EmissionProfile profile;        // axis in the camera frame (+z)
    double modulation_phase_rad = 0.0;   // CW: the modulation's phase at scene time 0
    FrameSelection on_frames;            // the frames it is on
    bool seen_by_others = true;          // the other sensors see its light
    bool continuous_wave = true;         // modulation_phase_rad is a CW emitter's

    /// The emitter as a light in the world for the camera at `world_from_camera`.
    sim::PointLight light(const sim::Affine3d& world_from_camera) const;
    nlohmann::json to_json() const;
};

/// Reads an "emitter" block (absent: the defaults); `continuous_wave` also reads a CW
/// emitter's modulation_phase_deg. Throws ConfigError.
TofEmitter read_tof_emitter(const std::optional<sim::Params>& block, bool continuous_wave);

}  // namespace depthsim::sensors
