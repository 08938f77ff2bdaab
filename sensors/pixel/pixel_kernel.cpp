// The pixel model's lane kernel (pixel_kernel.h), one function per SIMD level.

#include "sensors/pixel/pixel_kernel.h"

#include "sim/error.h"
#include "sim/simd_lanes.h"

#include <algorithm>

namespace depthsim::sensors::pixel_kernel {

namespace {

#define DEPTHSIM_LANES_PART "sensors/pixel/pixel_kernel_level.h"
#include "sim/simd_lanes_levels.h"

}  // namespace

void convert(sim::SimdLevel level, const Constants& constants, const sim::LaneStream& stream,
             const Run& run) {
    const std::size_t n = run.signal_e.size();
    DS_CHECK(run.prnu.size() == n && run.dsnu.size() == n && run.dn.size() == n &&
                 (run.offset_e.empty() || run.offset_e.size() == n) &&
                 (run.electrons_mean.empty() || run.electrons_mean.size() == n),
             "a run of {} pixels with {} gains, {} offsets, {} extra offsets, {} outputs", n,
             run.prnu.size(), run.dsnu.size(), run.offset_e.size(), run.dn.size());
    switch (level) {
        case sim::SimdLevel::kScalar:
            return sse2::convert(constants, stream, run);
        case sim::SimdLevel::kAvx2:
            return avx2::convert(constants, stream, run);
        case sim::SimdLevel::kAvx512:
            return avx512::convert(constants, stream, run);
    }
}

}  // namespace depthsim::sensors::pixel_kernel
