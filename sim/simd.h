#pragma once
// The instruction sets of the SIMD kernels, chosen at run time, and the one place that says
// what each needs. A level's CPU features are stated once, in the string its kernels are
// compiled for (DEPTHSIM_TARGET_AVX2, DEPTHSIM_TARGET_AVX512), and that same string is what
// the CPU is checked for: a level runs only where the CPU has every feature any of its
// kernels may use. Every level of a kernel gives the same bits as its scalar form, so the
// level is a matter of speed only; a target whose functions use these macros is built with
// -ffp-contract=off (a fused multiply-add would round differently; estimators/CMakeLists.txt).
//
// The environment variable DEPTHSIM_SIMD=scalar|avx2|avx512 forces a level (to run the
// scalar paths on an AVX-512 machine, or to compare levels); unset, the best level this CPU
// runs is used.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

/// The CPU features of the AVX2 kernels, in GCC target-attribute names, comma separated.
#define DEPTHSIM_SIMD_AVX2_FEATURES "avx2,popcnt"
/// The CPU features of the AVX-512 kernels: the AVX2 ones (they call AVX2 helpers), the
/// 512-bit float and integer (byte and word) operations, their 128- and 256-bit forms, and
/// the 64-bit lane popcount of the census Hamming costs.
#define DEPTHSIM_SIMD_AVX512_FEATURES \
    DEPTHSIM_SIMD_AVX2_FEATURES ",avx512f,avx512bw,avx512vl,avx512vpopcntdq"

/// Compiles a function for SimdLevel::kAvx2.
#define DEPTHSIM_TARGET_AVX2 __attribute__((target(DEPTHSIM_SIMD_AVX2_FEATURES)))
/// Compiles a function for SimdLevel::kAvx512.
#define DEPTHSIM_TARGET_AVX512 __attribute__((target(DEPTHSIM_SIMD_AVX512_FEATURES)))

/// Opens a region whose functions, templates and lambdas included, are all compiled for
/// `features` (one of the strings above), until DEPTHSIM_TARGET_REGION_END: GCC's target
/// pragma, or clang's attribute pragma (clang ignores GCC's, and it refuses a call that
/// passes a 256- or 512-bit vector to or from a function not compiled for its width, so a
/// kernel whose templates take such vectors must be defined inside a region,
/// sim/simd_lanes_levels.h). Headers that are not part of the kernel are included before
/// the region opens: an inline function of theirs compiled inside it would clash with the
/// baseline copy of other files.
#define DEPTHSIM_SIMD_PRAGMA(text) _Pragma(#text)
#if defined(__clang__)
#define DEPTHSIM_TARGET_REGION_BEGIN(features) \
    DEPTHSIM_SIMD_PRAGMA(                      \
        clang attribute push(__attribute__((target(features))), apply_to = function))
#define DEPTHSIM_TARGET_REGION_END _Pragma("clang attribute pop")
#else
#define DEPTHSIM_TARGET_REGION_BEGIN(features) \
    _Pragma("GCC push_options") DEPTHSIM_SIMD_PRAGMA(GCC target(features))
#define DEPTHSIM_TARGET_REGION_END _Pragma("GCC pop_options")
#endif

namespace depthsim::sim {

/// The instruction sets of the SIMD kernels, in increasing order; kScalar is the x86-64
/// baseline.
enum class SimdLevel { kScalar, kAvx2, kAvx512 };

/// CPU feature names as GCC's target attribute and __builtin_cpu_supports spell them.
using CpuFeatures = std::vector<std::string>;

/// The features `level`'s kernels are compiled for, from its target string (none for
/// kScalar).
const CpuFeatures& simd_features(SimdLevel level);

/// The features of any level that this CPU has (detected once).
const CpuFeatures& cpu_simd_features();

/// The features of `level` that `cpu` lacks, in the level's order (empty: `cpu` runs it).
CpuFeatures missing_simd_features(SimdLevel level, const CpuFeatures& cpu = cpu_simd_features());

/// The best level whose every feature `cpu` has.
SimdLevel detected_simd_level(const CpuFeatures& cpu = cpu_simd_features());

/// Every level `cpu` runs, kScalar first.
std::vector<SimdLevel> supported_simd_levels(const CpuFeatures& cpu = cpu_simd_features());

/// "scalar", "avx2" or "avx512".
std::string to_string(SimdLevel level);

/// The level named `name` (as to_string spells it), or nullopt.
std::optional<SimdLevel> parse_simd_level(std::string_view name);

/// The level for DEPTHSIM_SIMD = `value` on a CPU with `cpu`: the detected one where `value`
/// is null or empty, else the level it names; throws UsageError for an unknown name
/// ("DEPTHSIM_SIMD=avx3: not a SIMD level (scalar, avx2, avx512)") or a level `cpu` cannot
/// run ("DEPTHSIM_SIMD=avx512: this CPU lacks avx512vpopcntdq").
SimdLevel simd_level_from_env(const char* value, const CpuFeatures& cpu = cpu_simd_features());

/// The level to run: simd_level_from_env of this process's DEPTHSIM_SIMD.
SimdLevel simd_level();

/// Throws UsageError ("SIMD level avx512: this CPU lacks avx512vpopcntdq") unless `cpu`
/// runs `level`.
void require_simd_level(SimdLevel level, const CpuFeatures& cpu = cpu_simd_features());

}  // namespace depthsim::sim
