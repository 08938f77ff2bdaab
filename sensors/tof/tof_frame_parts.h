#pragma once
// What every ToF sensor's frame has alike: the camera ground truth plus the ToF
// ground-truth channels, and the camera part of the sidecar.
//
//   tof.path_direct_m    m  emitter -> surface -> camera optical path through the pixel
//                           centre (+inf: no surface)
//   tof.direct_fraction  1  share of the received own-light signal on one-bounce paths
//                           (NaN: no signal)

#include "sensors/camera/camera_params.h"
#include "sensors/camera/lens.h"
#include "sensors/pixel/sensor_array.h"
#include "sensors/sensor.h"
#include "sim/camera_model.h"
#include "sim/frame.h"
#include "sim/math.h"
#include "sim/scene.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>

namespace depthsim::sensors {

/// Renders the ground truth of `model` at `world_from_camera` into `frame` and adds the
/// two ToF channels above; `signal(i)` gives pixel i's (all, direct) own-light signal.
void add_tof_ground_truth(const sim::Scene& scene, const sim::CameraModel& model,
                          const sim::Affine3d& world_from_camera,
                          const sim::Vec3d& emitter_offset_m,
                          const std::function<std::pair<double, double>(std::size_t)>& signal,
                          sim::Frame& frame);

/// The sidecar keys of the camera: sensor_type, size, intrinsics, distortion, pose,
/// conventions, units (raw in `raw_unit`), lens, photosites, frame and time.
void describe_tof_camera(const char* sensor_type, const CameraConfig& camera,
                         const sim::Affine3d& world_from_camera, const Lens& lens,
                         const SensorArray& array, const char* raw_unit,
                         const FrameRequest& request, nlohmann::json& meta);

}  // namespace depthsim::sensors
