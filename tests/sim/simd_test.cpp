// The SIMD level: names, the DEPTHSIM_SIMD value and its refusals, and detection, on
// feature lists passed in (so the refusals are tested on any CPU).

#include "sim/simd.h"

#include "sim/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>

namespace depthsim::sim {
namespace {

constexpr SimdLevel kAllLevels[] = {SimdLevel::kScalar, SimdLevel::kAvx2, SimdLevel::kAvx512};

// A CPU with every feature of `level` but `lacking`.
CpuFeatures cpu_with(SimdLevel level, const std::string& lacking = "") {
    CpuFeatures out;
    for (const std::string& f : simd_features(level)) {
        if (f != lacking) out.push_back(f);
    }
    return out;
}

// The message of the UsageError that simd_level_from_env(value, cpu) throws ("" if none).
std::string refusal(const char* value, const CpuFeatures& cpu) {
    try {
        simd_level_from_env(value, cpu);
    } catch (const UsageError& e) {
        return e.what();
    }
    return "";
}

TEST(SimdLevel, NamesRoundTrip) {
    EXPECT_EQ(to_string(SimdLevel::kScalar), "scalar");
    EXPECT_EQ(to_string(SimdLevel::kAvx2), "avx2");
    EXPECT_EQ(to_string(SimdLevel::kAvx512), "avx512");
    for (const SimdLevel level : kAllLevels) EXPECT_EQ(parse_simd_level(to_string(level)), level);
    for (const char* bad : {"", "AVX2", "avx", "avx512bw", "scalar "}) {
        EXPECT_EQ(parse_simd_level(bad), std::nullopt) << bad;
    }
}

// Each level's features include those of the level below (an AVX-512 kernel calls AVX2
// helpers), and the AVX-512 level has what its kernels use beyond AVX2.
TEST(SimdLevel, EachLevelHasTheFeaturesOfTheLevelBelow) {
    EXPECT_TRUE(simd_features(SimdLevel::kScalar).empty());
    const CpuFeatures& avx2 = simd_features(SimdLevel::kAvx2);
    const CpuFeatures& avx512 = simd_features(SimdLevel::kAvx512);
    EXPECT_EQ(avx2, (CpuFeatures{"avx2", "popcnt"}));
    for (const std::string& f : avx2) {
        EXPECT_NE(std::find(avx512.begin(), avx512.end(), f), avx512.end()) << f;
    }
    for (const char* f : {"avx512f", "avx512bw", "avx512vl", "avx512vpopcntdq"}) {
        EXPECT_NE(std::find(avx512.begin(), avx512.end(), f), avx512.end()) << f;
    }
}

TEST(SimdLevel, DetectedIsTheBestLevelWithEveryFeature) {
    EXPECT_EQ(detected_simd_level({}), SimdLevel::kScalar);
    EXPECT_EQ(detected_simd_level(cpu_with(SimdLevel::kAvx2, "popcnt")), SimdLevel::kScalar);
    EXPECT_EQ(detected_simd_level(cpu_with(SimdLevel::kAvx2)), SimdLevel::kAvx2);
    EXPECT_EQ(detected_simd_level(cpu_with(SimdLevel::kAvx512, "avx512vpopcntdq")),
              SimdLevel::kAvx2);
    EXPECT_EQ(detected_simd_level(cpu_with(SimdLevel::kAvx512)), SimdLevel::kAvx512);
    // AVX-512 without AVX2 is not a CPU, but the rule holds: every feature, or not the level.
    EXPECT_EQ(detected_simd_level(cpu_with(SimdLevel::kAvx512, "avx2")), SimdLevel::kScalar);
    EXPECT_EQ(supported_simd_levels(cpu_with(SimdLevel::kAvx512)),
              (std::vector<SimdLevel>{SimdLevel::kScalar, SimdLevel::kAvx2, SimdLevel::kAvx512}));
    EXPECT_EQ(supported_simd_levels({}), std::vector<SimdLevel>{SimdLevel::kScalar});
}

TEST(SimdLevel, EnvValueForcesALevel) {
    const CpuFeatures all = cpu_with(SimdLevel::kAvx512);
    for (const SimdLevel level : kAllLevels) {
        EXPECT_EQ(simd_level_from_env(to_string(level).c_str(), all), level);
    }
    EXPECT_EQ(simd_level_from_env("scalar", {}), SimdLevel::kScalar);
    // Unset or empty: the detected level.
    EXPECT_EQ(simd_level_from_env(nullptr, all), SimdLevel::kAvx512);
    EXPECT_EQ(simd_level_from_env("", cpu_with(SimdLevel::kAvx2)), SimdLevel::kAvx2);
}

TEST(SimdLevel, EnvRefusesAnUnknownName) {
    EXPECT_EQ(refusal("avx3", cpu_with(SimdLevel::kAvx512)),
              "DEPTHSIM_SIMD=avx3: not a SIMD level (scalar, avx2, avx512)");
    EXPECT_EQ(refusal("AVX512", cpu_with(SimdLevel::kAvx512)),
              "DEPTHSIM_SIMD=AVX512: not a SIMD level (scalar, avx2, avx512)");
}

TEST(SimdLevel, EnvRefusesALevelThisCpuCannotRun) {
    EXPECT_EQ(refusal("avx512", cpu_with(SimdLevel::kAvx512, "avx512vpopcntdq")),
              "DEPTHSIM_SIMD=avx512: this CPU lacks avx512vpopcntdq");
    EXPECT_EQ(refusal("avx2", {}), "DEPTHSIM_SIMD=avx2: this CPU lacks avx2, popcnt");
    EXPECT_EQ(refusal("avx512", cpu_with(SimdLevel::kAvx512)), "");
}

TEST(SimdLevel, RequireRefusesALevelThisCpuCannotRun) {
    EXPECT_NO_THROW(require_simd_level(SimdLevel::kAvx2, cpu_with(SimdLevel::kAvx2)));
    EXPECT_NO_THROW(require_simd_level(SimdLevel::kScalar, {}));
    try {
        require_simd_level(SimdLevel::kAvx512, cpu_with(SimdLevel::kAvx512, "avx512bw"));
        ADD_FAILURE() << "no error";
    } catch (const UsageError& e) {
        EXPECT_STREQ(e.what(), "SIMD level avx512: this CPU lacks avx512bw");
    }
}

// This CPU: its features are among the levels' (detection knows every one), it runs the
// detected level and every level below, and simd_level() follows DEPTHSIM_SIMD.
TEST(SimdLevel, ThisCpuRunsTheDetectedLevel) {
    const CpuFeatures& cpu = cpu_simd_features();
    const CpuFeatures& avx512 = simd_features(SimdLevel::kAvx512);
    for (const std::string& f : cpu) {
        EXPECT_NE(std::find(avx512.begin(), avx512.end(), f), avx512.end()) << f;
    }
    const std::vector<SimdLevel> levels = supported_simd_levels();
    ASSERT_FALSE(levels.empty());
    EXPECT_EQ(levels.front(), SimdLevel::kScalar);
    EXPECT_EQ(levels.back(), detected_simd_level());
    for (const SimdLevel level : levels) EXPECT_NO_THROW(require_simd_level(level));
    auto outcome = [](SimdLevel (*level)()) -> std::string {
        try {
            return to_string(level());
        } catch (const UsageError& e) {
            return e.what();
        }
    };
    EXPECT_EQ(outcome(simd_level),
              outcome([] { return simd_level_from_env(std::getenv("DEPTHSIM_SIMD")); }));
}

}  // namespace
}  // namespace depthsim::sim
