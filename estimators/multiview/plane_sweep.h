#pragma once
// Multi-view plane-sweep stereo (Collins 1996; Gallup et al. 2007 for several sweep
// directions): depth of a reference view from N >= 2 calibrated views.
//
// For each plane hypothesis n . X = d (reference camera frame, unit normal n facing the
// camera), every reference pixel's ray meets the plane at X; X is projected into each
// other view through its full camera model (intrinsics and distortion) and the image is
// sampled there bilinearly. The matching cost of a hypothesis is 1 - NCC between the
// reference window and the warped window (zero-mean normalised cross-correlation over a
// square window), or the window's mean absolute difference, averaged over the views that
// see the whole window. The planes of one normal are spaced uniformly in inverse depth
// between depth_min_m and depth_max_m, measured along the reference optical axis; the
// winner over every plane of every normal is refined by a parabola through the costs of
// its two neighbours in inverse depth.

#include "sim/camera_model.h"
#include "sim/math.h"

#include <cstdint>
#include <vector>

namespace depthsim::estimators {

/// One calibrated image: its camera model, pose and grey values (row-major, any scale
/// common to all views; NaN = no data).
struct CalibratedView {
    sim::CameraModel model;
    sim::Affine3d world_from_camera = sim::Affine3d::Identity();
    std::vector<float> image;
};

enum class SweepCost {
    kNcc,  // 1 - zero-mean NCC over the window, in [0, 2]
    kSad,  // mean absolute difference over the window, image units
};

struct PlaneSweepOptions {
    double depth_min_m = 0.5;
    double depth_max_m = 10.0;
    int planes = 128;       // per normal, >= 3
    int window_radius = 3;  // the window is (2r + 1)^2 pixels
    SweepCost cost = SweepCost::kNcc;
    /// Plane normals in the reference camera frame (unit after normalising, z < 0 so the
    /// plane faces the camera is not required: the sign is irrelevant). The default is
    /// the fronto-parallel sweep.
    std::vector<sim::Vec3d> normals{sim::Vec3d(0.0, 0.0, 1.0)};
    /// A pixel is invalid if its best cost exceeds this (NCC: 1 - correlation).
    double max_cost = 0.5;
    /// A pixel is invalid if the reference window's standard deviation is below this
    /// (image units): no texture, no match.
    double min_texture = 1e-3;
};

/// Why a pixel has no depth (0 = valid).
enum class SweepInvalid : std::uint32_t {
    kValid = 0,
    kNoViews = 1,      // no other view saw the window for any plane
    kTextureless = 2,  // the reference window has no texture
    kHighCost = 3,     // the best cost exceeds max_cost
    kAtBoundary = 4,   // the best plane is the first or last: depth outside the sweep
};

struct PlaneSweepResult {
    int width = 0;
    int height = 0;
    std::vector<float> depth_m;               // z-depth in the reference camera; +inf where invalid
    std::vector<float> cost;                  // best cost (before refinement); NaN where no view
    std::vector<std::uint32_t> normal_index;  // which normal won
    std::vector<std::uint32_t> invalid;       // SweepInvalid per pixel
};

/// Sweeps `views[reference]` against every other view. Throws sim::UsageError for
/// fewer than two views, mismatched image sizes, or options out of range. Uses TBB;
/// the result does not depend on the thread count.
PlaneSweepResult plane_sweep(const std::vector<CalibratedView>& views, std::size_t reference,
                             const PlaneSweepOptions& options);

}  // namespace depthsim::estimators
