// Run-time choice of the SIMD level (see simd.h).

#include "sim/simd.h"

#include "sim/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <iterator>
#include <utility>

namespace depthsim::sim {

namespace {

constexpr SimdLevel kLevels[] = {SimdLevel::kScalar, SimdLevel::kAvx2, SimdLevel::kAvx512};

CpuFeatures split(std::string_view list) {
    CpuFeatures out;
    while (!list.empty()) {
        const std::size_t comma = std::min(list.find(','), list.size());
        out.emplace_back(list.substr(0, comma));
        list.remove_prefix(std::min(comma + 1, list.size()));
    }
    return out;
}

std::string joined(const CpuFeatures& features) {
    std::string out;
    for (const std::string& f : features) out += (out.empty() ? "" : ", ") + f;
    return out;
}

// __builtin_cpu_supports takes a string literal only, hence one entry per feature a level
// names (detect_features checks that none is missing). For the AVX and AVX-512 features it
// also checks that the OS saves their registers.
#define DS_CPU_FEATURE(name) \
    std::pair<std::string_view, bool> { name, __builtin_cpu_supports(name) != 0 }

CpuFeatures detect_features() {
    __builtin_cpu_init();
    const std::pair<std::string_view, bool> table[] = {
        DS_CPU_FEATURE("avx2"),     DS_CPU_FEATURE("popcnt"),   DS_CPU_FEATURE("avx512f"),
        DS_CPU_FEATURE("avx512bw"), DS_CPU_FEATURE("avx512vl"), DS_CPU_FEATURE("avx512vpopcntdq")};
    CpuFeatures out;
    for (const SimdLevel level : kLevels) {
        for (const std::string& feature : simd_features(level)) {
            const auto* entry = std::find_if(std::begin(table), std::end(table),
                                             [&](const auto& e) { return e.first == feature; });
            DS_CHECK(entry != std::end(table), "SIMD feature {} is not detected", feature);
            if (entry->second && std::find(out.begin(), out.end(), feature) == out.end())
                out.push_back(feature);
        }
    }
    return out;
}
#undef DS_CPU_FEATURE

}  // namespace

const CpuFeatures& simd_features(SimdLevel level) {
    static const CpuFeatures none, avx2 = split(DEPTHSIM_SIMD_AVX2_FEATURES),
                                   avx512 = split(DEPTHSIM_SIMD_AVX512_FEATURES);
    switch (level) {
        case SimdLevel::kScalar:
            return none;
        case SimdLevel::kAvx2:
            return avx2;
        case SimdLevel::kAvx512:
            return avx512;
    }
    return none;
}

const CpuFeatures& cpu_simd_features() {
    static const CpuFeatures features = detect_features();
    return features;
}

CpuFeatures missing_simd_features(SimdLevel level, const CpuFeatures& cpu) {
    CpuFeatures missing;
    for (const std::string& feature : simd_features(level)) {
        if (std::find(cpu.begin(), cpu.end(), feature) == cpu.end()) missing.push_back(feature);
    }
    return missing;
}

SimdLevel detected_simd_level(const CpuFeatures& cpu) { return supported_simd_levels(cpu).back(); }

std::vector<SimdLevel> supported_simd_levels(const CpuFeatures& cpu) {
    std::vector<SimdLevel> out;
    for (const SimdLevel level : kLevels) {
        if (missing_simd_features(level, cpu).empty()) out.push_back(level);
    }
    return out;
}

std::string to_string(SimdLevel level) {
    switch (level) {
        case SimdLevel::kScalar:
            return "scalar";
        case SimdLevel::kAvx2:
            return "avx2";
        case SimdLevel::kAvx512:
            return "avx512";
    }
    return "?";
}

std::optional<SimdLevel> parse_simd_level(std::string_view name) {
    for (const SimdLevel level : kLevels) {
        if (name == to_string(level)) return level;
    }
    return std::nullopt;
}

SimdLevel simd_level_from_env(const char* value, const CpuFeatures& cpu) {
    if (value == nullptr || *value == '\0') return detected_simd_level(cpu);
    const std::optional<SimdLevel> level = parse_simd_level(value);
    if (!level) {
        throw UsageError(
            fmt::format("DEPTHSIM_SIMD={}: not a SIMD level (scalar, avx2, avx512)", value));
    }
    const CpuFeatures missing = missing_simd_features(*level, cpu);
    if (!missing.empty()) {
        throw UsageError(
            fmt::format("DEPTHSIM_SIMD={}: this CPU lacks {}", value, joined(missing)));
    }
    return *level;
}

SimdLevel simd_level() { return simd_level_from_env(std::getenv("DEPTHSIM_SIMD")); }

void require_simd_level(SimdLevel level, const CpuFeatures& cpu) {
    // The kernels check their level on every call (a packet's camera rays, a chunk of pixels):
    // for this CPU the answer is looked up, not searched for again.
    if (&cpu == &cpu_simd_features()) {
        static const std::array<bool, std::size(kLevels)> runs = [] {
            std::array<bool, std::size(kLevels)> out{};
            for (const SimdLevel l : kLevels) {
                out[static_cast<std::size_t>(l)] = missing_simd_features(l).empty();
            }
            return out;
        }();
        if (runs[static_cast<std::size_t>(level)]) return;
    }
    const CpuFeatures missing = missing_simd_features(level, cpu);
    if (!missing.empty()) {
        throw UsageError(
            fmt::format("SIMD level {}: this CPU lacks {}", to_string(level), joined(missing)));
    }
}

}  // namespace depthsim::sim
