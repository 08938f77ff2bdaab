#pragma once
// Per-pixel stereo ground truth computed from a view's exact surface points:
// disparity of a rectified pair, the non-occlusion mask (a visibility ray to the
// other camera) and Middlebury's depth-discontinuity mask. Planes are row-major,
// top row first, like every frame channel.

#include "sim/camera_model.h"
#include "sim/math.h"
#include "sim/scene.h"

#include <span>
#include <vector>

namespace depthsim::sensors {

/// Rectified disparity f * b / Z (px) of every camera-frame point (+inf where the
/// point is not finite or Z <= 0), computed in double and rounded once to float.
std::vector<float> rectified_disparity(std::span<const sim::Vec3d> points_cam, double focal_px,
                                       double baseline_m);

/// 1 where the surface point of a pixel of view A (camera-frame `points_cam`, A at
/// `world_from_a`) is also seen by camera B: it projects inside B's image (pixel
/// centres at integers, so u in [-0.5, W - 0.5), v likewise) in front of B, and
/// nothing blocks the segment from the point to B's centre (an occlusion ray,
/// excluding 1e-5 of the scene's scale at each end so the point's own surface does
/// not count); 0 otherwise and where there is no surface. Thread-safe; uses TBB,
/// deterministic.
std::vector<float> visibility_mask(const sim::Scene& scene, std::span<const sim::Vec3d> points_cam,
                                   const sim::Affine3d& world_from_a, const sim::CameraModel& b,
                                   const sim::Affine3d& world_from_b);

/// Middlebury's discontinuity regions (Scharstein and Szeliski, "A taxonomy and
/// evaluation of dense two-frame stereo correspondence algorithms", IJCV 47, 2002,
/// sec. 5.1: "pixels whose neighboring disparities differ by more than
/// eval_disp_gap, dilated by a window of width eval_discont_width"; defaults 2 px
/// and 9). A pixel is a jump pixel if its disparity and that of its right or lower
/// neighbour differ by more than `gap_px`, or exactly one of the two is unknown
/// (non-finite: surface against background); both pixels of such a pair are jump
/// pixels. The result is 1 within the `width_px` x `width_px` square window
/// (odd width, centred) of any jump pixel, else 0.
std::vector<float> discontinuity_mask(std::span<const float> disparity, int width, int height,
                                      double gap_px, int width_px);

}  // namespace depthsim::sensors
