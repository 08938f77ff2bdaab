#pragma once
// The rendering benchmark's camera and scene: OpenCV's calibrated 640x480 sample lens
// looking down at 45 degrees onto a displaced terrain mesh of about 96k triangles that
// fills the whole view, with nine instances of three glTF sample models standing on it
// and a large ground plane underneath, so that every pixel's ray hits a triangle.

#include "sim/camera_model.h"
#include "sim/math.h"
#include "sim/scene_desc.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>

namespace depthsim::bench {

/// The 640x480 camera of tests/data/calibration/opencv_left_intrinsics.yml.
sim::CameraModel make_left_camera();

/// make_left_camera()'s lens at `scale` of its size (pixel centres at integers).
// Focal lengths scale; the principal point as c' = (c + 0.5) scale - 0.5.
sim::CameraModel scaled_left_camera(double scale);

/// world_from_camera of the benchmark camera: 9 m up, looking down at 45 degrees.
sim::Affine3d benchmark_pose();

/// Instances of the benchmark scene: 0 is the terrain, 1 the ground plane, the rest glTF models.
inline constexpr std::uint32_t kFirstModelInstance = 2;

/// What make_benchmark_scene() built, for the report.
struct SceneStats {
    std::size_t terrain_triangles = 0;
    std::size_t terrain_triangles_in_view = 0;  // with a vertex that projects into the image
    std::size_t model_triangles = 0;            // summed over instances (each instance counted)
    std::size_t model_instances = 0;
    std::size_t unique_triangles = 0;  // stored once per prototype
    std::size_t total_triangles() const { return terrain_triangles + model_triangles + 2; }
};

/// Builds the scene seen by `model` at `world_from_camera`: the terrain is a grid laid
/// out in the camera's pixel coordinates (so its ~`terrain_triangles` triangles all
/// project into the image, each covering about 3 px) and projected onto the displaced
/// ground. glTF models are read from `gltf_dir` (tests/data/gltf); throws
/// scenes::AssetError if one is missing, InternalError if a pixel ray points upward.
sim::SceneDesc make_benchmark_scene(const sim::CameraModel& model,
                                    const sim::Affine3d& world_from_camera,
                                    std::size_t terrain_triangles,
                                    const std::filesystem::path& gltf_dir, SceneStats& stats);

}  // namespace depthsim::bench
