#include "sim/png_io.h"

#include "sim/error.h"
#include "tests/support/error_message.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace depthsim::sim {
namespace {

namespace fs = std::filesystem;
using depthsim::testing::read_file;
using depthsim::testing::ScratchDir;
using ::testing::StartsWith;

template <typename T>
std::vector<float> as_floats(const std::vector<T>& v) {
    return std::vector<float>(v.begin(), v.end());
}

std::vector<std::uint8_t> rgb_pattern(int width, int height) {
    std::vector<std::uint8_t> p(static_cast<std::size_t>(width) * height * 3);
    for (std::size_t i = 0; i < p.size(); ++i)
        p[i] = static_cast<std::uint8_t>((i * 37 + 11) % 256);
    p[0] = 0;
    p[1] = 255;
    return p;
}

TEST(PngIo, RoundTrips8BitRgbExactly) {
    ScratchDir dir;
    const std::vector<std::uint8_t> pixels = rgb_pattern(7, 5);
    write_png(dir / "rgb.png", 7, 5, 3, pixels);
    const ImageF image = read_image(dir / "rgb.png");
    EXPECT_EQ(image.width, 7);
    EXPECT_EQ(image.height, 5);
    EXPECT_EQ(image.channels, 3);
    EXPECT_EQ(image.bits, 8);
    EXPECT_EQ(image.pixels, as_floats(pixels));  // 0..255, not normalised
}

TEST(PngIo, RoundTrips16BitGreyExactlyAndUnnormalised) {
    ScratchDir dir;
    // KITTI-style disparity x 256: 0 (invalid), 1, 256 * 12.5, the maximum, and more.
    std::vector<std::uint16_t> pixels = {0, 1, 3200, 65535, 256, 40000};
    for (int i = 0; i < 6; ++i) pixels.push_back(static_cast<std::uint16_t>(9973 * i));
    write_png(dir / "disp.png", 4, 3, 1, pixels);
    const ImageF image = read_image(dir / "disp.png");
    EXPECT_EQ(image.width, 4);
    EXPECT_EQ(image.height, 3);
    EXPECT_EQ(image.channels, 1);
    EXPECT_EQ(image.bits, 16);
    EXPECT_EQ(image.pixels, as_floats(pixels));
}

TEST(PngIo, RoundTripsRgbaWithoutPremultiplying) {
    ScratchDir dir;
    // Colour under alpha 0 and 128 would change if alpha were (un)premultiplied.
    const std::vector<std::uint8_t> pixels = {200, 100, 50, 0, 255, 1, 7, 128};
    write_png(dir / "rgba.png", 2, 1, 4, pixels);
    const ImageF image = read_image(dir / "rgba.png");
    EXPECT_EQ(image.channels, 4);
    EXPECT_EQ(image.pixels, as_floats(pixels));
    const std::vector<std::uint16_t> deep = {60000, 3, 65535, 0};
    write_png(dir / "ga16.png", 2, 1, 2, deep);
    EXPECT_EQ(read_image(dir / "ga16.png").pixels, as_floats(deep));
}

TEST(PngIo, SamePixelsGiveIdenticalBytesWithoutTimestamp) {
    ScratchDir dir;
    write_png(dir / "a.png", 7, 5, 3, rgb_pattern(7, 5));
    write_png(dir / "b.png", 7, 5, 3, rgb_pattern(7, 5));
    const std::string a = read_file(dir / "a.png");
    EXPECT_EQ(a.substr(1, 3), "PNG");
    EXPECT_EQ(a, read_file(dir / "b.png"));
    EXPECT_EQ(a.find("tIME"), std::string::npos);  // PNG's modification-time chunk
}

TEST(PngIo, WriteLeavesOnlyTheTargetFile) {
    ScratchDir dir;
    write_png(dir / "out/cam/000000_preview.png", 7, 5, 3, rgb_pattern(7, 5));
    EXPECT_TRUE(fs::is_regular_file(dir / "out/cam/000000_preview.png"));
    EXPECT_EQ(dir.file_count(), 1);
}

TEST(PngIo, FailedWriteNamesPathAndLeavesExistingDirectory) {
    ScratchDir dir;
    dir.write("x.png/keep.txt", "keep");
    const fs::path target = dir / "x.png";
    EXPECT_EQ(testing::message_of<IoError>([&] { write_png(target, 7, 5, 3, rgb_pattern(7, 5)); }),
              target.string() + ": cannot write: Is a directory");
    EXPECT_EQ(dir.file_count(), 1);
}

TEST(ReadImage, MissingFileThrowsNamingPath) {
    ScratchDir dir;
    const fs::path path = dir / "missing.png";
    EXPECT_EQ(testing::message_of<IoError>([&] { read_image(path); }),
              path.string() + ": cannot read image: No such file or directory");
}

TEST(ReadImage, GarbageBytesThrowNamingPath) {
    ScratchDir dir;
    const fs::path path = dir.write("garbage.png", "definitely not a PNG");
    EXPECT_THAT(testing::message_of<IoError>([&] { read_image(path); }),
                StartsWith(path.string() + ": cannot read image: "));
    const fs::path unknown = dir.write("garbage.unknown", "no reader for this");
    EXPECT_THAT(testing::message_of<IoError>([&] { read_image(unknown); }),
                StartsWith(unknown.string() + ": cannot read image: "));
}

}  // namespace
}  // namespace depthsim::sim
