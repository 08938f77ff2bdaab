#pragma once
// Semi-global matching in one pass from the top, with 5 paths: along the row both ways and
// the 3 from the row above (the directions of OpenCV's StereoSGBM MODE_SGBM). Each row's S is
// complete once its own paths are done, so there is no S volume and no second sweep: about
// 5/8 of the 8-path work, no frame-sized buffer (40-80 MB at 640 x 480 with 64-128
// disparities), and rows come out in order, one pass behind the input. The price is the
// paths from below: a pixel sees no support from under it (see the README's SGM section).
//
// The image is split into horizontal stripes (SgmStripeLayout, fixed by the height), which
// run in parallel as OpenCV's MODE_SGBM_3WAY runs its stripes: the paths from above of a
// stripe start a few warm-up rows above its first row, from zero, as they do at the top of
// the image. So S near a stripe's top differs slightly from that of one pass over the whole
// image; the layout does not depend on the thread count, and neither do the bits.
//
// In a stripe, rows are pipelined (sgm_stripe_pipeline.h), a few in flight: the costs and
// right-to-left paths of two rows at a time (their dependency chains interleave), then each
// row's 4 paths from the left and above (rows in order, always on the thread that runs the
// stripe, whose cache keeps their line buffers), then `on_row`; the first and last steps go
// to tasks an idle thread may take. Integer sums: the same bits on any thread count.

#include "estimators/stereo/cost_volume.h"
#include "estimators/stereo/sgm.h"
#include "estimators/stereo/sgm_sweeps.h"

#include <vector>

namespace depthsim::estimators::stereo {

/// One stripe of the single pass: its paths from above start at row `warmup` <= `begin`, and
/// it gives S rows [begin, end).
struct SgmStripe {
    int warmup = 0;
    int begin = 0;
    int end = 0;
};

/// The stripes of an image `height` rows tall: height / stripe_rows of them (rounded, at
/// least 1), covering [0, height) in order; the first, which needs no warm-up, is taller by
/// half the warm-up, so each has about the same work.
std::vector<SgmStripe> sgm_stripes(int height, const SgmStripeLayout& layout);

/// Runs the 5-path single pass on the costs of `costs` (penalties `params`, `left` for the
/// adaptive P2) and gives each finished S row to `on_row` (rows in any order, several at a
/// time from different threads). problem.stripes sets the stripes.
/// Requirements, `scratch` and `level` as sgm_rows.
void sgm_rows_single_pass(const SgmProblem& problem, const CostRowFn& costs, const GreyImage& left,
                          const SgmParams& params, const SumRowFn& on_row, SgmScratch* scratch,
                          sim::SimdLevel level);

/// sgm_rows_single_pass on a stored cost volume, collected into the S volume (for tests).
CostVolume16 sgm_aggregate_single_pass(const CostVolume16& cost, const GreyImage& left,
                                       const SgmParams& params, sim::SimdLevel level,
                                       const SgmStripeLayout& stripes = {});

}  // namespace depthsim::estimators::stereo
