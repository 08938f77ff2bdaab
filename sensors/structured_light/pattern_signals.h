#pragma once
// The camera images of a whole pattern stack from one path-tracing pass. The
// projector is a delta emitter whose contribution is linear in the pattern value
// it sends: each path records, for every projector connection, the pattern pixel
// it came from and its photo-electrons for a white pixel; the light of every other
// source is pattern-independent. The image of pattern k is then, per camera pixel,
//
//   signal_k = ambient + sum over connections of electrons * pattern_k[pixel],
//
// equal (to rounding) to rendering the camera with the projector showing pattern k
// (sensors/camera/camera_image.h with the projector as sensor emitter), at the cost
// of one render for the whole stack.

#include "sensors/camera/camera_image.h"
#include "sensors/camera/lens.h"
#include "sensors/pixel/sensor_array.h"
#include "sim/camera_model.h"
#include "sim/emitters.h"
#include "sim/path_tracer.h"
#include "sim/scene.h"

#include <vector>

namespace depthsim::sensors {

struct PatternSignals {
    std::vector<std::vector<double>> signal_e;  // [pattern][pixel] expected photo-electrons
    /// [light][pixel]: the electrons of each further light of the sensor's emitters (other
    /// sensors' lights, at full power), kept apart: the caller weighs them per pattern.
    std::vector<std::vector<double>> foreign_e;
    sim::PathStats stats;  // rays traced for the whole stack
};

/// Renders the expected photo-electrons of the camera (as render_image does) for
/// every pattern in `patterns` (each the projector's width x height values, row-major),
/// with `projector` the sensor's emitters holding the projector showing an all-white
/// pattern (already placed in the world) and, after it, any other sensors' lights (whose
/// electrons go to PatternSignals::foreign_e), with samples spread over the exposure of
/// `shutter` if given (motion blur: `scene` over that exposure, sim::Scene::during).
/// Thread-safe; uses TBB; a pure function of its arguments and `key`.
PatternSignals render_pattern_signals(const sim::Scene& scene, const sim::CameraModel& model,
                                      const Lens& lens, const SensorArray& array,
                                      const sim::Affine3d& world_from_camera,
                                      const ImageSettings& settings, const SampleKey& key,
                                      const sim::Emitters& projector,
                                      const std::vector<const std::vector<float>*>& patterns,
                                      const Shutter* shutter = nullptr);

}  // namespace depthsim::sensors
