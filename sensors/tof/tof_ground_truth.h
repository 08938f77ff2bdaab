#pragma once
// The ground truth every ToF sensor's frame has: the camera's plus two ToF channels.
//
//   tof.path_direct_m    m  emitter -> surface -> camera optical path through the pixel
//                           centre (+inf: no surface)
//   tof.direct_fraction  1  share of the received own-light signal on one-bounce paths
//                           (NaN: no signal)

#include "sim/camera_model.h"
#include "sim/frame.h"
#include "sim/math.h"
#include "sim/scene.h"

#include <cstddef>
#include <functional>
#include <utility>

namespace depthsim::sensors {

/// Renders the ground truth of `model` at `world_from_camera` into `frame` and adds the
/// two ToF channels above; `signal(i)` gives pixel i's (all, direct) own-light signal.
void add_tof_ground_truth(const sim::Scene& scene, const sim::CameraModel& model,
                          const sim::Affine3d& world_from_camera,
                          const sim::Vec3d& emitter_offset_m,
                          const std::function<std::pair<double, double>(std::size_t)>& signal,
                          sim::Frame& frame);

}  // namespace depthsim::sensors
