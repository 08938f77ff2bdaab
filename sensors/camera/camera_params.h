#pragma once
// The camera block shared by every camera-based sensor: name, image size,
// intrinsics, distortion and pose.

#include "sim/camera_model.h"
#include "sim/math.h"
#include "sim/params.h"

#include <nlohmann/json.hpp>

#include <string>

namespace depthsim::sensors {

/// A sensor block's name, image size (px), intrinsics, distortion and pose.
struct CameraConfig {
    std::string name;
    int width = 0;
    int height = 0;
    sim::Intrinsics intrinsics;
    sim::Distortion distortion;
    sim::Affine3d world_from_camera = sim::Affine3d::Identity();
};

/// Reads `name`, `width`, `height`, `intrinsics`, `distortion` and `pose` from a
/// sensor block (other keys are left for the caller). Throws ConfigError.
CameraConfig read_camera_config(const sim::Params& block);

/// The camera model (size, intrinsics, distortion) of a camera block.
sim::CameraModel camera_model(const CameraConfig& camera);

/// Checks a sensor name: non-empty, letters, digits, '_', '-', '.', not starting
/// with '.' (it becomes a folder name).
std::string read_sensor_name(const sim::Params& block);

}  // namespace depthsim::sensors
