// Inputs the fuzz targets found (tests/fuzz/regressions/) for the scoring readers: each is
// refused with a clean, one-line error, and the specific bugs are checked by name.

#include "tests/support/fuzz_regressions.h"

#include "estimators/scoring/npy_reader.h"
#include "estimators/scoring/score_calibration.h"
#include "estimators/scoring/score_map.h"
#include "sim/error.h"
#include "tests/support/error_message.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <iterator>
#include <string>

namespace depthsim::estimators::scoring {
namespace {

using depthsim::testing::expect_clean_outcome;
using depthsim::testing::fuzz_regressions;
using depthsim::testing::message_of;
using depthsim::testing::ScratchDir;

TEST(FuzzRegressions, EveryCalibNpyAndScoreMapInputIsRefusedCleanly) {
    for (const auto& input : fuzz_regressions("middlebury_calib")) {
        expect_clean_outcome(input, [&] { read_middlebury_calib(input); });
    }
    for (const auto& input : fuzz_regressions("npy")) {
        expect_clean_outcome(input, [&] { read_npy(input); });
    }
    // As tests/fuzz/fuzz_score_map.cpp: byte 0 picks the extension and the kind.
    const ScratchDir dir;
    for (const auto& input : fuzz_regressions("score_map")) {
        std::ifstream in(input, std::ios::binary);
        const std::string bytes{std::istreambuf_iterator<char>(in), {}};
        if (bytes.empty()) continue;
        const auto b = static_cast<unsigned char>(bytes[0]);
        constexpr std::array<const char*, 4> kNames = {"m.pfm", "m.exr", "m.png", "m.npy"};
        constexpr std::array<MapKind, 3> kKinds = {MapKind::kDepth, MapKind::kRange,
                                                   MapKind::kDisparity};
        const auto path = dir.write(kNames[b % 4], bytes.substr(1));
        expect_clean_outcome(input,
                             [&] { read_score_map(path.string(), kKinds[(b / 4) % 3], 1.0); });
    }
}

// fuzz_middlebury_calib: width=1e308 was converted to int (undefined behaviour, UBSan's
// float-cast-overflow); counts are now whole numbers in [0, 2^24].
TEST(FuzzRegressions, CalibTxtCountsOutsideIntAreRefused) {
    const ScratchDir dir;
    const std::string head = "cam0=[100 0 16; 0 100 12; 0 0 1]\ndoffs=0\nbaseline=100\n";
    const auto huge = dir.write("huge.txt", head + "width=1e308\nheight=24\n");
    EXPECT_EQ(message_of<sim::ConfigError>([&] { read_middlebury_calib(huge); }),
              huge.string() + ": width: expected a whole number in [0, 2^24], got 1e+308");
    const auto half = dir.write("half.txt", head + "width=32\nheight=23.5\n");
    EXPECT_EQ(message_of<sim::ConfigError>([&] { read_middlebury_calib(half); }),
              half.string() + ": height: expected a whole number in [0, 2^24], got 23.5");
    const auto ndisp = dir.write("ndisp.txt", head + "width=32\nheight=24\nndisp=-3e9\n");
    EXPECT_EQ(message_of<sim::ConfigError>([&] { read_middlebury_calib(ndisp); }),
              ndisp.string() + ": ndisp: expected a whole number in [0, 2^24], got -3000000000");
    const std::string regression =
        testing::fuzz_regression("middlebury_calib", "width_1e308.txt").string();
    EXPECT_EQ(message_of<sim::ConfigError>([&] { read_middlebury_calib(regression); }),
              regression + ": width: expected a whole number in [0, 2^24], got 1e+308");
}

}  // namespace
}  // namespace depthsim::estimators::scoring
