// The 5-path single pass (see sgm_single_pass.h).

#include "estimators/stereo/sgm_single_pass.h"

#include "estimators/stereo/sgm_line_buffers.h"
#include "estimators/stereo/sgm_stripe_pipeline.h"
#include "sim/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace depthsim::estimators::stereo {

std::vector<SgmStripe> sgm_stripes(int height, const SgmStripeLayout& layout) {
    const int warmup = std::max(0, layout.warmup_rows);
    const int count = layout.stripe_rows <= 0
                          ? 1
                          : std::max(1, static_cast<int>(std::lround(static_cast<double>(height) /
                                                                     layout.stripe_rows)));
    // A warm-up row costs about half an own row (no right-to-left path, no selection), so
    // stripe 0, which has none, owns that much more: equal work per stripe.
    const double share = (height + 0.5 * warmup * (count - 1)) / count;
    if (count == 1 || share - 0.5 * warmup < 1.0) return {{0, 0, height}};
    std::vector<SgmStripe> stripes;
    int begin = 0;
    for (int k = 0; k < count; ++k) {
        const int end = k + 1 == count
                            ? height
                            : static_cast<int>(std::lround(share + k * (share - 0.5 * warmup)));
        stripes.push_back({k == 0 ? 0 : std::max(0, begin - warmup), begin, end});
        begin = end;
    }
    return stripes;
}

void sgm_rows_single_pass(const SgmProblem& problem, const CostRowFn& costs, const GreyImage& left,
                          const SgmParams& params, const SumRowFn& on_row, SgmScratch* scratch,
                          sim::SimdLevel level) {
    check_sgm_problem(problem, left, params);
    const int w = problem.width;
    const int lanes = sgm_lanes(problem.disparities);
    SgmScratch local;
    SgmScratch::Buffers& buffers = (scratch != nullptr ? *scratch : local).buffers();
    buffers.penalties.compute(params, left, level);
    // Lanes 0 .. lanes - 1 zero between sentinels: the predecessor of a path entering.
    AlignedVector<std::int16_t> zero(2 * kSgmLead + static_cast<std::size_t>(lanes), kSgmPadCost);
    std::fill(zero.begin() + kSgmLead, zero.begin() + kSgmLead + lanes, std::int16_t{0});
    const PassContext context{problem,
                              costs,
                              on_row,
                              buffers.penalties,
                              along_rows_kernel(level),
                              path_row_kernel(level, 4),
                              lanes,
                              static_cast<std::size_t>(lanes) + kSgmLead,
                              static_cast<std::int16_t>(params.p1),
                              zero.data()};
    const std::vector<SgmStripe> stripes = sgm_stripes(problem.height, problem.stripes);
    buffers.stripes.resize(stripes.size());
    for (SgmScratch::Buffers::StripeBuffers& s : buffers.stripes) {
        s.state.prepare(w, lanes);
        s.slots.resize(kStripeRowsInFlight);
        for (PassSlot& slot : s.slots) slot.prepare(w, lanes);
    }
    // The stripes are fixed by the image's height, not by the thread count: the same bits on
    // any number of threads.
    sim::parallel_for(
        tbb::blocked_range<std::size_t>(0, stripes.size(), 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t k = r.begin(); k != r.end(); ++k) {
                StripePipeline(context, stripes[k], buffers.stripes[k].state,
                               buffers.stripes[k].slots)
                    .run();
            }
        },
        tbb::simple_partitioner());
}

CostVolume16 sgm_aggregate_single_pass(const CostVolume16& cost, const GreyImage& left,
                                       const SgmParams& params, sim::SimdLevel level,
                                       const SgmStripeLayout& stripes) {
    return aggregate_volume(sgm_rows_single_pass, cost, left, params, level, stripes);
}

}  // namespace depthsim::estimators::stereo
