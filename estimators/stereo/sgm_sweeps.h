#pragma once
// Semi-global matching with line buffers (the fast path; sgm.h's sgm_aggregate is the
// reference and gives the same S bits). Two sweeps run in parallel: top-down (the paths from
// the left, upper left, above and upper right) and bottom-up (the other 4). Each keeps only
// the previous row's path costs and computes its cost rows itself; the two meet in one
// padded int16 S volume. Whichever sweep reaches a row second adds its part once the first
// has finished that row, then hands the complete S row to a callback (e.g. the disparity
// selection). The first writes its S row with non-temporal stores (it is read much later);
// the second adds its own into a row buffer that stays in cache. Integer sums commute, so
// the bits do not depend on which sweep came first, nor on the thread count; a sweep that
// comes second waits only for a row that the other is computing, so one thread works too.

#include "estimators/stereo/cost_volume.h"
#include "estimators/stereo/sgm.h"
#include "estimators/stereo/sgm_kernel.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>

namespace depthsim::estimators::stereo {

/// Fills row y's costs: `out` + x * stride holds C(x, y, 0 .. D-1) (the lanes beyond D
/// are set by the caller). Called from two threads at once, so it must be thread-safe.
using CostRowFn = std::function<void(int y, std::uint16_t* out, std::size_t stride)>;

/// Receives row y of S: S(x, y, d) at `row`[x * stride + d], d < D. Called once per row,
/// from either sweep's thread (rows may come in any order, two at a time).
using SumRowFn = std::function<void(int y, const std::uint16_t* row, std::size_t stride)>;

/// How the single pass (sgm_single_pass.h) splits the image into horizontal stripes that run
/// in parallel: about `stripe_rows` rows each (0: one stripe), the paths from above of each
/// but the first starting `warmup_rows` rows higher. Fixed by the image's height, not by the
/// thread count. The two sweeps ignore it.
///
/// The defaults: 2 stripes at 480 rows, 3 at 720, 5 at 1080. 32 rows of warm-up moved the
/// bad-1.0 of the single pass (with the fit on the costs) on the rendered scenes of
/// tests/estimators/stereo_rendered_test.cpp by less than 0.01 %, and cost 3 % of the
/// one-thread time at 480 rows.
struct SgmStripeLayout {
    int stripe_rows = 240;
    int warmup_rows = 32;
};

/// The problem: a width x height reference image, D disparities, costs <= max_cost.
struct SgmProblem {
    int width = 0;
    int height = 0;
    int disparities = 0;
    int max_cost = 0;
    SgmStripeLayout stripes{};
};

/// sgm_rows' buffers (the S volume, each sweep's line buffers), kept from one call to the
/// next: a sequence of frames of one size allocates them once (on this machine the page
/// faults of a fresh 40 MB S volume cost as much as a third of the path recursion). One
/// call at a time.
class SgmScratch {
  public:
    SgmScratch();
    ~SgmScratch();
    SgmScratch(const SgmScratch&) = delete;
    SgmScratch& operator=(const SgmScratch&) = delete;

    struct Buffers;
    Buffers& buffers() { return *m_buffers; }

  private:
    std::unique_ptr<Buffers> m_buffers;
};

/// Runs SGM on the costs of `costs` with penalties `params` (`left`: the reference image,
/// for the adaptive P2) and gives each finished S row to `on_row`. Requires max_cost + P2
/// <= kMaxSgmCostPlusP2 and 0 <= P1 <= P2 (InternalError otherwise). `scratch`, if given,
/// keeps the buffers for the next call. The same bits on every `level`.
void sgm_rows(const SgmProblem& problem, const CostRowFn& costs, const GreyImage& left,
              const SgmParams& params, const SumRowFn& on_row, SgmScratch* scratch,
              sim::SimdLevel level);

/// sgm_rows on a stored cost volume, collected into the S volume: the same bits as
/// sgm_aggregate.
CostVolume16 sgm_aggregate_fast(const CostVolume16& cost, const GreyImage& left,
                                const SgmParams& params, sim::SimdLevel level);

}  // namespace depthsim::estimators::stereo
