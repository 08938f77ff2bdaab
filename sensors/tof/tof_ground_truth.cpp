#include "sensors/tof/tof_ground_truth.h"

#include "sensors/camera/ground_truth_render.h"
#include "sim/parallel.h"

#include <tbb/blocked_range.h>

#include <vector>

namespace depthsim::sensors {

void add_tof_ground_truth(const sim::Scene& scene, const sim::CameraModel& model,
                          const sim::Affine3d& world_from_camera,
                          const sim::Vec3d& emitter_offset_m,
                          const std::function<std::pair<double, double>(std::size_t)>& signal,
                          sim::Frame& frame) {
    std::vector<sim::Vec3d> points;
    GroundTruthOptions options;
    options.points_cam = &points;
    render_ground_truth(scene, model, world_from_camera, options, frame);
    auto path = frame.add_float(
        "tof.path_direct_m", "m",
        "emitter -> surface -> camera optical path through the pixel centre", sim::kInfF);
    auto fraction =
        frame.add_float("tof.direct_fraction", "",
                        "share of the received own-light signal on one-bounce paths", sim::kNaNF);
    sim::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i < r.end(); ++i) {
                              if (points[i].allFinite()) {
                                  path[i] = static_cast<float>(
                                      points[i].norm() + (points[i] - emitter_offset_m).norm());
                              }
                              const auto [all, direct] = signal(i);
                              if (all > 0.0) fraction[i] = static_cast<float>(direct / all);
                          }
                      });
}

}  // namespace depthsim::sensors
