#pragma once
// Semi-global matching in one pass from the top, with 5 paths: along the row both ways and
// the 3 from the row above (the directions of OpenCV's StereoSGBM MODE_SGBM). Each row's S is
// complete once its own paths are done, so there is no S volume and no second sweep: about
// 5/8 of the 8-path work, no frame-sized buffer (40-80 MB at 640 x 480 with 64-128
// disparities), and rows come out in order, one pass behind the input. The price is the
// paths from below: a pixel sees no support from under it (see the README's SGM section).
//
// Rows are pipelined, a few in flight: a row's costs and right-to-left path, then its 4 paths
// from the left and above (rows in order, always on the calling thread, whose cache keeps
// their line buffers), then `on_row`; the first and last steps go to tasks other threads
// may take. Integer sums: the same bits on any thread count.

#include "estimators/stereo/cost_volume.h"
#include "estimators/stereo/sgm.h"
#include "estimators/stereo/sgm_sweeps.h"

namespace depthsim::estimators::stereo {

/// Runs the 5-path single pass on the costs of `costs` (penalties `params`, `left` for the
/// adaptive P2) and gives each finished S row to `on_row` (rows in any order, possibly two at
/// a time from different threads).
/// Requirements and `scratch` as sgm_rows.
void sgm_rows_single_pass(const SgmProblem& problem, const CostRowFn& costs,
                          const GreyImage& left, const SgmParams& params, const SumRowFn& on_row,
                          SgmScratch* scratch = nullptr, SimdLevel level = best_simd_level());

/// sgm_rows_single_pass on a stored cost volume, collected into the S volume (for tests).
CostVolume16 sgm_aggregate_single_pass(const CostVolume16& cost, const GreyImage& left,
                                       const SgmParams& params,
                                       SimdLevel level = best_simd_level());

}  // namespace depthsim::estimators::stereo
