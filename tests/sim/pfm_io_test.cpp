#include "sim/pfm_io.h"

#include "sim/error.h"
#include "tests/support/error_message.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace depthsim::sim {
namespace {

namespace fs = std::filesystem;
using depthsim::testing::read_file;
using depthsim::testing::ScratchDir;

constexpr float kInf = std::numeric_limits<float>::infinity();

std::string bytes(std::initializer_list<int> values) {
    std::string s;
    for (int v : values) s.push_back(static_cast<char>(v));
    return s;
}

std::vector<std::uint32_t> bits_of(const std::vector<float>& values) {
    std::vector<std::uint32_t> out;
    for (float v : values) out.push_back(std::bit_cast<std::uint32_t>(v));
    return out;
}

TEST(PfmIo, WritesMiddleburyLayoutBottomRowFirstLittleEndian) {
    ScratchDir dir;
    // Top row (1, 2), bottom row (3, +inf = unknown disparity).
    write_pfm(dir / "disp0.pfm", 2, 2, 1, std::vector<float>{1.0f, 2.0f, 3.0f, kInf});
    const std::string want = "Pf\n2 2\n-1\n" + bytes({0x00, 0x00, 0x40, 0x40,    // 3.0f
                                                      0x00, 0x00, 0x80, 0x7F,    // +inf
                                                      0x00, 0x00, 0x80, 0x3F,    // 1.0f
                                                      0x00, 0x00, 0x00, 0x40});  // 2.0f
    EXPECT_EQ(read_file(dir / "disp0.pfm"), want);
    EXPECT_EQ(dir.file_count(), 1);  // no temporary left
}

TEST(PfmIo, RoundTripsThreeChannelsExactly) {
    ScratchDir dir;
    std::vector<float> pixels = {kInf,   -0.0f, std::numeric_limits<float>::quiet_NaN(),
                                 1e-40f, -kInf, 3.5f};
    for (int i = 0; i < 12; ++i) pixels.push_back(0.1f * i - 0.5f);
    write_pfm(dir / "rgb.pfm", 3, 2, 3, pixels);
    EXPECT_EQ(read_file(dir / "rgb.pfm").substr(0, 3), "PF\n");
    const ImageF image = read_pfm(dir / "rgb.pfm");
    EXPECT_EQ(image.width, 3);
    EXPECT_EQ(image.height, 2);
    EXPECT_EQ(image.channels, 3);
    EXPECT_EQ(image.bits, 32);
    EXPECT_EQ(bits_of(image.pixels), bits_of(pixels));
}

TEST(PfmIo, ReadsBigEndianBottomRowFirst) {
    ScratchDir dir;
    // Positive scale: big-endian. File rows: bottom (1.5, -inf), then top (-2, 0.25).
    const std::string file = "Pf\n2 2\n1.0\n" + bytes({0x3F, 0xC0, 0x00, 0x00,    // 1.5f
                                                       0xFF, 0x80, 0x00, 0x00,    // -inf
                                                       0xC0, 0x00, 0x00, 0x00,    // -2.0f
                                                       0x3E, 0x80, 0x00, 0x00});  // 0.25f
    const ImageF image = read_pfm(dir.write("be.pfm", file));
    EXPECT_EQ(image.pixels, (std::vector<float>{-2.0f, 0.25f, 1.5f, -kInf}));
}

TEST(PfmIo, AcceptsAnyWhitespaceBetweenHeaderFields) {
    ScratchDir dir;
    const ImageF image =
        read_pfm(dir.write("ws.pfm", "Pf  1\t1\r\n-1.000000\n" + bytes({0, 0, 0x80, 0x3F})));
    EXPECT_EQ(image.pixels, std::vector<float>{1.0f});
}

TEST(PfmIo, MalformedFilesThrowNamingPathAndProblem) {
    ScratchDir dir;
    const std::string one = bytes({0, 0, 0x80, 0x3F});
    const struct {
        std::string contents;
        std::string reason;
    } cases[] = {
        {"", "header ends before the magic number"},
        {"P6\n1 1\n-1\n" + one, "header must start with 'Pf' or 'PF', found 'P6'"},
        {"Pf\n0 1\n-1\n" + one, "width must be an integer in [1, 268435456], found '0'"},
        {"Pf\n1 x1\n-1\n" + one, "height must be an integer in [1, 268435456], found 'x1'"},
        {"Pf\n1 1.5\n-1\n" + one, "height must be an integer in [1, 268435456], found '1.5'"},
        {"Pf\n1 1\n0\n" + one,
         "scale must be a non-zero number (negative: little-endian), found '0'"},
        {"Pf\n1 1\nnan\n" + one,
         "scale must be a non-zero number (negative: little-endian), found 'nan'"},
        {"Pf\n1 1", "header ends after the height"},
        {"Pf\n2 2\n-1\n" + one + one + one, "a 2x2 Pf needs 16 bytes of pixel data, found 12"},
        {"PF\n1 1\n-1\n" + one + one + one + one,
         "a 1x1 PF needs 12 bytes of pixel data, found 16"},
    };
    for (const auto& c : cases) {
        const fs::path path = dir.write("bad.pfm", c.contents);
        EXPECT_EQ(testing::message_of<IoError>([&] { read_pfm(path); }),
                  path.string() + ": cannot read PFM: " + c.reason);
    }
}

TEST(PfmIo, MissingFileThrowsNamingPath) {
    ScratchDir dir;
    const fs::path path = dir / "missing.pfm";
    EXPECT_EQ(testing::message_of<IoError>([&] { read_pfm(path); }),
              path.string() + ": cannot read PFM: No such file or directory");
}

}  // namespace
}  // namespace depthsim::sim
