#include "sensors/tof/tof_frame_parts.h"

#include "sensors/camera/ground_truth_render.h"
#include "sim/lens_params.h"
#include "sim/pose.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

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
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 4096),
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

void describe_tof_camera(const char* sensor_type, const CameraConfig& camera,
                         const sim::Affine3d& world_from_camera, const Lens& lens,
                         const SensorArray& array, const char* raw_unit,
                         const FrameRequest& request, nlohmann::json& meta) {
    meta["sensor_type"] = sensor_type;
    meta["width"] = camera.width;
    meta["height"] = camera.height;
    meta["intrinsics"] = sim::intrinsics_json(camera.intrinsics);
    meta["distortion"] = sim::distortion_json(camera.distortion);
    meta["distortion_model"] = "opencv";
    meta["world_from_camera"] = sim::matrix4_json(world_from_camera.matrix());
    meta["camera_frame"] = "opencv: x right, y down, z forward";
    meta["pixel_convention"] = "centre of pixel (i, j) at (u, v) = (i, j)";
    meta["units"] = {{"length", "m"}, {"time", "s"}, {"raw", raw_unit}, {"charge", "e-"}};
    meta["lens"] = lens.to_json();
    meta["photosites"] = array.to_json();
    meta["frame"] = request.frame;
    meta["time_s"] = request.time_s;
}

}  // namespace depthsim::sensors
