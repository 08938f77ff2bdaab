#pragma once
// Scenes several test files render.

#include <string>

namespace depthsim::testing {

/// A CW-ToF camera (32 x 24, three frequencies, default noisy pixels) facing a wall at 3 m
/// with a ball in front of it (depth edges), light paths of up to `max_bounces` bounces.
inline std::string tof_wall_and_ball_scene(int max_bounces) {
    return R"({
  "seed": 11,
  "objects": [
    {"shape": "plane", "size_m": [40, 40], "transform": {"translation_m": [0, 0, 3]},
     "material": {"model": "lambertian", "base_color": [0.8, 0.8, 0.8]}},
    {"shape": "sphere", "radius_m": 0.3, "transform": {"translation_m": [0.3, 0, 1.5]},
     "material": {"model": "lambertian", "base_color": [0.6, 0.6, 0.6]}}],
  "sensors": [{"name": "tof", "type": "tof_cw", "width": 32, "height": 24,
               "intrinsics": {"fx": 30, "fy": 30, "cx": 15.5, "cy": 11.5},
               "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
               "modulation_hz": [80e6, 16e6, 120e6], "exposure_s": 2e-3,
               "render": {"max_bounces": )" +
           std::to_string(max_bounces) + R"(, "samples_per_pixel": 2}}]
})";
}

}  // namespace depthsim::testing
