#pragma once
// Ground truth of motion for a camera: optical flow to the next and the previous frame,
// and scene flow, from the exact surface point of each pixel's ground-truth ray.
//
// The point X seen through the centre of pixel (i, j) at the frame's time t is fixed on
// its instance. At t' = t + dt (the next frame; t - dt for the previous one) it lies at
// X' = world_from_object(t') object_from_world(t) X and the camera at pose(t') sees it at
// (u', v') = project(X'). Channels (float, NaN where the pixel has no surface or X' does
// not project: behind the camera or outside the lens model's domain):
//   flow.u, flow.v            (px)  (u' - u, v' - v) for t + dt, (u, v) = project(X) (the
//                                    pixel centre (i, j) to the lens model's inversion
//                                    tolerance)
//   flow.valid                       1 where X' is inside the image (u' in [-0.5, W - 0.5),
//                                    v' likewise) and visible at t + dt — decided by
//                                    tracing a ray at that time from the camera centre
//                                    to X', whose first hit must be X' itself — else 0
//   flow_back.u, flow_back.v, flow_back.valid   the same for t - dt
//   sflow.X, sflow.Y, sflow.Z  (m)   the point's motion X(t + dt) - X(t) in the camera frame
//                                    at t (OpenCV axes); zero for a still point, whatever
//                                    the camera does
// Rigid instances move exactly (their transforms at both times); a still point seen by a
// still camera has flow and scene flow exactly 0.

#include "sim/camera_model.h"
#include "sim/frame.h"
#include "sim/math.h"
#include "sim/scene.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace depthsim::sensors {

/// The camera's pose at a scene time.
using PoseAt = std::function<sim::Affine3d(double time_s)>;

/// What add_flow_ground_truth() needs of the frame's ground truth.
struct FlowInputs {
    const sim::Scene& scene;  // posed at time_s
    const sim::CameraModel& model;
    PoseAt pose_at;
    double time_s = 0.0;
    double period_s = 0.0;                      // time to the next frame, > 0
    const std::vector<sim::Vec3d>& points_cam;  // per pixel, at time_s (+inf: none)
    const std::vector<std::uint32_t>& instances;
    /// Only the rows [row_begin, row_end) (-1: to the last); the flow channels are added
    /// if missing and the other rows left as they are (a rolling shutter's rows).
    int row_begin = 0;
    int row_end = -1;
};

/// Adds the flow channels above to `frame` (or overwrites the rows of `in` in them).
/// Thread-safe; uses TBB.
void add_flow_ground_truth(const FlowInputs& in, sim::Frame& frame);

}  // namespace depthsim::sensors
