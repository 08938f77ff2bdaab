// Compiles a file's lane kernels once per SIMD level (sim/simd_lanes.h): includes the level
// part named by DEPTHSIM_LANES_PART (a header without an include guard) in namespace sse2 for
// SimdLevel::kScalar, avx2 and avx512, each inside a region compiled for its level
// (sim/simd.h), with `LevelIsa` the level's Isa. Include it inside the file's own (usually
// anonymous) namespace, after every header the part needs; no include guard, on purpose.
//
//     #define DEPTHSIM_LANES_PART "sim/rng_lanes_level.h"
//     #include "sim/simd_lanes_levels.h"
//     ... avx2::philox(...) ...

#ifndef DEPTHSIM_LANES_PART
#error "define DEPTHSIM_LANES_PART (the level part's file name) before including this file"
#endif
#ifndef DEPTHSIM_SIMD_LANES_H_INCLUDED
#error "include sim/simd_lanes.h before sim/simd_lanes_levels.h"
#endif

#define DEPTHSIM_LANES_LEVEL_PART 1

namespace sse2 {
using LevelIsa = ::depthsim::sim::lanes::IsaSse2;
#include DEPTHSIM_LANES_PART
}  // namespace sse2

DEPTHSIM_TARGET_REGION_BEGIN(DEPTHSIM_SIMD_AVX2_FEATURES)
namespace avx2 {
using LevelIsa = ::depthsim::sim::lanes::IsaAvx2;
#include DEPTHSIM_LANES_PART
}  // namespace avx2
DEPTHSIM_TARGET_REGION_END

DEPTHSIM_TARGET_REGION_BEGIN(DEPTHSIM_SIMD_AVX512_FEATURES)
namespace avx512 {
using LevelIsa = ::depthsim::sim::lanes::IsaAvx512;
#include DEPTHSIM_LANES_PART
}  // namespace avx512
DEPTHSIM_TARGET_REGION_END

#undef DEPTHSIM_LANES_LEVEL_PART
#undef DEPTHSIM_LANES_PART
