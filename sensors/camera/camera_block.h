#pragma once
// The keys every camera-based sensor block shares — name, size, intrinsics,
// distortion, pose, lens, pixel, exposure_s, render (the table is in
// sensors/camera/camera_sensor.cpp) — and the camera keys of its sidecar. Read by
// the "camera" and "stereo" sensors (camera_view.h) and by "structured_light".

#include "sensors/camera/camera_image.h"
#include "sensors/camera/camera_params.h"
#include "sensors/camera/lens.h"
#include "sensors/pixel/pixel_model.h"
#include "sensors/pixel/sensor_array.h"
#include "sensors/sensor.h"
#include "sim/math.h"
#include "sim/params.h"

#include <nlohmann/json.hpp>

#include <cstdint>

namespace depthsim::sensors {

/// A camera block's shared keys read into values.
struct CameraBlock {
    CameraConfig camera;
    Lens lens;
    SensorArray array;
    PixelModelParams pixel;
    ImageSettings image;
};

/// Reads name, size, intrinsics, distortion, pose, pixel, lens, exposure_s and render
/// from a sensor block, recording the defaults of absent pixel, lens and render blocks;
/// the caller reads its own keys and calls finish(). Throws ConfigError.
CameraBlock read_camera_block(const sim::Params& block);

/// The "render" block's values as the sidecar records them.
nlohmann::json render_json(const ImageSettings& settings);

/// Writes the sidecar keys of the camera itself: sensor_type, size, intrinsics,
/// distortion, `world_from_camera`, the frame and pixel conventions, lens, photosites,
/// frame and time (not "units": they differ between sensor families).
void describe_camera_geometry(const char* sensor_type, const CameraConfig& camera,
                              const sim::Affine3d& world_from_camera, const Lens& lens,
                              const SensorArray& array, const FrameRequest& request,
                              nlohmann::json& meta);

/// Writes the sidecar keys of an imaging camera: describe_camera_geometry() at the
/// block's pose, its units, exposure_s, render and the ADC's `adc_max_dn`.
void describe_camera_block(const char* sensor_type, const CameraBlock& block,
                           std::uint32_t adc_max_dn, const FrameRequest& request,
                           nlohmann::json& meta);

}  // namespace depthsim::sensors
