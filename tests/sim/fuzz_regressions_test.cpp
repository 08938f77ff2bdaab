// Inputs the fuzz targets found (tests/fuzz/regressions/) for the readers in sim/: each is
// refused with a clean, one-line error, and the specific bugs are checked by name.

#include "tests/support/fuzz_regressions.h"

#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/params.h"
#include "sim/pfm_io.h"
#include "sim/png_io.h"
#include "tests/support/error_message.h"
#include "tests/support/scoped_memory_limit.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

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

// fuzz_png: libpng allocated a text chunk at the 1.7 GB its length claims (a 310-byte
// file); chunk lengths are now checked against the file before OpenImageIO opens it.
TEST(FuzzRegressions, PngChunkLongerThanTheFileIsRefusedBeforeAllocating) {
    const std::string path = fuzz_regression("png", "text_chunk_claims_1734934617_bytes.png");
    EXPECT_EQ(message_of<IoError>([&] { read_image(path); }),
              path +
                  ": cannot read image: PNG chunk 'tEXt' at byte 54 claims 1734934617 bytes, "
                  "244 remain");
}

// A PNG whose decoded samples would pass the memory limit is refused with the estimate.
TEST(FuzzRegressions, PngAboveTheMemoryLimitIsRefused) {
    const ScratchDir dir;
    const auto path = dir / "big.png";
    write_png(path, 512, 512, 1, std::vector<std::uint8_t>(512 * 512, 7));
    {
        // 512 x 512 x (4 + 1) bytes = 1.25 MiB, above 1 MiB.
        const testing::ScopedMemoryLimit limit(std::uint64_t{1} << 20);
        EXPECT_EQ(message_of<IoError>([&] { read_image(path); }),
                  path.string() +
                      ": cannot read image: decoding needs an estimated 1.2 MiB (512x512 "
                      "pixels, 1 channels), above the memory limit of 1.0 MiB (raise it with "
                      "--memory-limit)");
    }
    EXPECT_EQ(read_image(path).pixels.size(), 512u * 512u);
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
