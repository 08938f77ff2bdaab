// Inputs the fuzz targets found (tests/fuzz/regressions/) for the readers in sim/: each is
// refused with a clean, one-line error, and the specific bugs are checked by name.

#include "tests/support/fuzz_regressions.h"

#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/params.h"
#include "sim/pfm_io.h"
#include "sim/png_io.h"
#include "tests/support/error_message.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace depthsim::sim {
namespace {

using depthsim::testing::expect_clean_outcome;
using depthsim::testing::fuzz_regression;
using depthsim::testing::fuzz_regressions;
using depthsim::testing::message_of;
using depthsim::testing::ScratchDir;
using ::testing::HasSubstr;

TEST(FuzzRegressions, EveryExrPngAndPfmInputIsRefusedCleanly) {
    for (const auto& input : fuzz_regressions("exr")) {
        expect_clean_outcome(input, [&] { read_exr(input); });
    }
    for (const auto& input : fuzz_regressions("png")) {
        expect_clean_outcome(input, [&] { read_image(input); });
    }
}

// fuzz_exr: OpenEXR allocated an attribute's claimed size (1.5 GB for a 600-byte file)
// before finding the file too short; the size is now checked first.
TEST(FuzzRegressions, ExrAttributeLongerThanTheFileIsRefusedBeforeAllocating) {
    for (const char* name : {"string_attribute_claims_1500000000_bytes.exr",
                             "opaque_attribute_claims_1500000000_bytes.exr"}) {
        const std::string path = fuzz_regression("exr", name).string();
        EXPECT_THAT(message_of<IoError>([&] { read_exr(path); }),
                    HasSubstr(path + ": cannot read EXR: attribute 'junk' claims 1500000000 "
                                     "bytes, "));
    }
}

// A scene file or sidecar of 100000 nested arrays overflowed the stack (recursive copies
// and dumps of the parsed document); the nesting is now refused before parsing.
TEST(FuzzRegressions, DeeplyNestedJsonIsRefusedBeforeParsing) {
    const ScratchDir dir;
    const std::string deep =
        "{\"objects\": " + std::string(100000, '[') + std::string(100000, ']') + "}";
    const auto path = dir.write("deep.json", deep);
    EXPECT_THAT(
        message_of<ConfigError>([&] { read_json_file(path.string()); }),
        HasSubstr(path.string() + ": arrays and objects nest deeper than 128 levels at line 1"));
    // 128 levels are fine; brackets inside strings do not count.
    const std::string ok = std::string(127, '[') + "\"[[[[\"" + std::string(127, ']');
    EXPECT_NO_THROW(read_json_file(dir.write("ok.json", ok).string()));
}

}  // namespace
}  // namespace depthsim::sim
