#pragma once
// Sub-pixel refinement of integer disparities on the images themselves, for methods whose
// aggregated costs are too coarse for a curve fit: SGM's census costs are integer Hamming
// distances smoothed by the path penalties, and a parabola through them locks onto whole
// pixels (measured on a textured fronto-parallel plane: mean error 0.17 px at a quarter
// pixel, 0.22 px at 3/8). Here the cost at d* - 1, d*, d* + 1 is the window SAD (or SSD) of
// the two images, and the fit of disparity_selection.h is applied to it; on the same
// plane SAD with the equiangular fit is within 0.06 px (Shimizu and Okutomi 2005: the
// equiangular line suits L1 costs, the parabola suits L2 costs).
//
// Plain SAD and SSD assume both views see a point equally bright. Vignetting breaks that: a
// point is imaged at different radii in the two views, so one view is darker by the
// cos^4 falloff ratio (a few per cent towards the edges), and the window SAD then mixes
// that brightness step into its V and biases the fit (measured 0.34 px mean error on a
// rendered textured plane with the default lens, against 0.06 px without vignetting).
// Zero-mean costs are invariant to the step: ZSAD subtracts each window's mean (invariant
// to an offset, nearly so to a gain of a few per cent), ZNCC = 1 - normalised
// cross-correlation of the zero-mean windows (invariant to gain and offset; L2-like, so
// use the parabola).

#include "estimators/stereo/cost_volume.h"
#include "estimators/stereo/disparity_selection.h"
#include "estimators/stereo/refinement_fixed_point.h"
#include "sim/simd.h"

#include <string>
#include <vector>

namespace depthsim::estimators::stereo {

/// The window cost used for refinement: sum |l - r|, sum (l - r)^2, sum |(l - mean_l) -
/// (r - mean_r)| and 1 - ZNCC(l, r) over the window.
enum class RefinementCost { kSad, kSsd, kZsad, kZncc };

/// refine_on_images' buffers (the images with padded edges, their window means), kept from
/// one call to the next so that a sequence of frames allocates them once.
struct RefinementScratch {
    std::vector<float> left, right, mean_left, mean_right;
    FixedPointScratch fixed;
};

/// refine_on_images in two steps, for a caller that refines rows as they become ready:
/// prepare() once per frame (the padded images and window means, or the fixed-point images
/// and sums, in `scratch`, which must outlive the plan), then refine_row() for each row, from
/// any threads (rows are independent). The same bits as refine_on_images.
class RefinementPlan {
  public:
    /// Prepares a frame for refine_row at `level` (UsageError if this CPU does not run it).
    void prepare(const GreyImage& left, const GreyImage& right, int window, RefinementCost cost,
                 Subpixel fit, RefinementScratch& scratch, sim::SimdLevel level);
    /// Refines the `width` disparities of row y in place.
    void refine_row(int y, float* disparity) const;

  private:
    const RefinementScratch* m_scratch = nullptr;
    RefinementCost m_cost = RefinementCost::kZsad;
    Subpixel m_fit = Subpixel::kEquiangular;
    sim::SimdLevel m_level = sim::SimdLevel::kScalar;
    int m_width = 0, m_height = 0, m_radius = 0, m_chunks = 0, m_pad = 0;
    bool m_fixed = false;
    FixedPointPlan m_fixed_plan;
};

/// The name used by the CLI and the sidecar ("sad", "ssd", "zsad", "zncc").
std::string to_string(RefinementCost cost);

/// Replaces each finite disparity d (px; its integer part round(d) is the winner) by
/// round(d) + delta, delta from the `fit` through the window x window (odd) `cost` of
/// left(x, y) against right(x - k, y) at k = round(d) - 1, round(d), round(d) + 1, clamped
/// to +/- 0.5; unchanged where k - 1 < 0 or x - k - 1 leaves the image. Window rows are
/// clipped to the image, columns clamped to its edge. Rows in parallel, each pixel a pure
/// function of the images; the cost is O(window^2) per shift, 3 shifts per pixel. SAD and
/// ZSAD run in fixed point where the images allow (refinement_fixed_point.h), SSD, ZNCC
/// and the rest in float. The same bits on every instruction set `level` and thread
/// count. `scratch`, if given, keeps the buffers for the next call (see RefinementScratch).
void refine_on_images(std::vector<float>& disparity, const GreyImage& left, const GreyImage& right,
                      int window, RefinementCost cost, Subpixel fit, sim::SimdLevel level,
                      RefinementScratch* scratch = nullptr);

}  // namespace depthsim::estimators::stereo
