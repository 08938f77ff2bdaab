#pragma once
// Ground truth of a projector seen by a camera: for each camera pixel's ground-truth
// surface point, the projector pixel it maps to and whether the projector lights it.
// Channels:
//
//   proj.u, proj.v    px  projector pixel coordinates of the surface point (centre of
//                         projector pixel (i, j) at (i, j), sim/conventions.h); NaN
//                         where no surface or outside the projector image
//   mask.proj_shadow  1   1 = not lit by the projector: outside its image, facing away
//                         from it, or occluded on the way to its centre (a visibility
//                         ray); 0 = lit; 1 where no surface

#include "sensors/structured_light/projector.h"
#include "sim/frame.h"
#include "sim/math.h"
#include "sim/scene.h"

#include <vector>

namespace depthsim::sensors {

/// Adds the channels above to `frame`, from `points_cam` (camera-frame surface point
/// of every pixel, +inf where no surface, as GroundTruthOptions::points_cam gives) and
/// the frame's ground-truth normals N.X, N.Y, N.Z (camera frame), for the camera at
/// `world_from_camera`. Thread-safe; uses TBB.
void add_projector_ground_truth(const sim::Scene& scene, const Projector& projector,
                                const sim::Affine3d& world_from_camera,
                                const std::vector<sim::Vec3d>& points_cam, sim::Frame& frame);

}  // namespace depthsim::sensors
