// Run-time instruction-set detection (see simd_level.h).

#include "estimators/stereo/simd_level.h"

namespace depthsim::estimators::stereo {

SimdLevel best_simd_level() {
    if (__builtin_cpu_supports("avx512bw")) return SimdLevel::kAvx512;
    if (__builtin_cpu_supports("avx2")) return SimdLevel::kAvx2;
    return SimdLevel::kScalar;
}

std::vector<SimdLevel> supported_simd_levels() {
    std::vector<SimdLevel> out{SimdLevel::kScalar};
    const SimdLevel best = best_simd_level();
    if (best != SimdLevel::kScalar) out.push_back(SimdLevel::kAvx2);
    if (best == SimdLevel::kAvx512) out.push_back(SimdLevel::kAvx512);
    return out;
}

}  // namespace depthsim::estimators::stereo
