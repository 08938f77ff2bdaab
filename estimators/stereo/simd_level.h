#pragma once
// The instruction sets the stereo kernels are compiled for, chosen at run time (the SGM path
// kernel, the sub-pixel refinement). Every level gives the same bits.

#include <vector>

namespace depthsim::estimators::stereo {

/// The instruction sets of the SIMD kernels.
enum class SimdLevel { kScalar, kAvx2, kAvx512 };

/// The best level this CPU runs (AVX-512 means AVX-512BW).
SimdLevel best_simd_level();
/// Every level this CPU runs, kScalar first.
std::vector<SimdLevel> supported_simd_levels();

}  // namespace depthsim::estimators::stereo
