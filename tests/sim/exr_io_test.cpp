#include "sim/exr_io.h"

#include "sim/error.h"
#include "sim/png_io.h"
#include "tests/support/error_message.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace depthsim::sim {
namespace {

namespace fs = std::filesystem;
using depthsim::testing::read_file;
using depthsim::testing::ScratchDir;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr float kInf = std::numeric_limits<float>::infinity();

// A 4x3 frame whose channels are deliberately not in alphabetical order and hold the
// values an EXR writer most easily gets wrong.
Frame example_frame() {
    Frame frame(4, 3);
    std::span<float> z = frame.add_float("Z", "m", "z-depth along the optical axis");
    const float specials[] = {kInf,
                              -kInf,
                              std::bit_cast<float>(0x7fc01234u),  // quiet NaN with a payload
                              -0.0f,
                              std::numeric_limits<float>::denorm_min(),
                              std::numeric_limits<float>::max(),
                              std::numeric_limits<float>::lowest(),
                              1.0f / 3.0f};
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = i < 8 ? specials[i] : 0.25f * i;
    std::span<float> px = frame.add_float("P.X", "m", "");
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = -1.5f * i;
    std::span<std::uint32_t> id = frame.add_uint("instance", "", "instance id, 0 = none");
    const std::uint32_t ids[] = {0u, 0xFFFFFFFFu, 1u, 0x80000000u, 123456789u};
    for (std::size_t i = 0; i < id.size(); ++i) id[i] = i < 5 ? ids[i] : 7u * i;
    frame.add_float("A", "", "", 2.0f);
    frame.metadata() = {{"seed", 42},
                        {"intrinsics", {{"fx", 525.0}, {"cx", 319.5}}},
                        {"name", "caf\u00e9 \"quoted\""},
                        {"list", {1, 2.5, nullptr, true}}};
    return frame;
}

std::vector<std::uint32_t> bits_of(std::span<const float> values) {
    std::vector<std::uint32_t> out;
    for (float v : values) out.push_back(std::bit_cast<std::uint32_t>(v));
    return out;
}

TEST(ExrIo, RoundTripsFloatAndUintChannelsExactly) {
    ScratchDir dir;
    const Frame frame = example_frame();
    write_exr(frame, dir / "f.exr");
    const Frame back = read_exr(dir / "f.exr");
    ASSERT_EQ(back.width(), 4);
    ASSERT_EQ(back.height(), 3);
    ASSERT_EQ(back.channels().size(), frame.channels().size());
    for (std::size_t c = 0; c < frame.channels().size(); ++c) {
        const Channel& want = frame.channels()[c];
        const Channel& got = back.channels()[c];
        EXPECT_EQ(got.name, want.name);  // frame order, not OpenEXR's alphabetical order
        EXPECT_EQ(got.unit, want.unit);
        EXPECT_EQ(got.description, want.description);
        ASSERT_EQ(got.type(), want.type()) << want.name;
        if (want.type() == ChannelType::kFloat32) {
            // Bit patterns, so that NaN payloads, -0 and infinities are compared too.
            EXPECT_EQ(bits_of(back.floats(want.name)), bits_of(frame.floats(want.name)))
                << want.name;
        } else {
            const auto w = frame.uints(want.name);
            const auto g = back.uints(want.name);
            EXPECT_EQ(std::vector<std::uint32_t>(g.begin(), g.end()),
                      std::vector<std::uint32_t>(w.begin(), w.end()));
        }
    }
    EXPECT_EQ(back.metadata(), frame.metadata());
}

TEST(ExrIo, SameFrameGivesIdenticalBytes) {
    ScratchDir dir;
    write_exr(example_frame(), dir / "a.exr");
    write_exr(example_frame(), dir / "b.exr");
    const std::string a = read_file(dir / "a.exr");
    EXPECT_GT(a.size(), 100u);
    EXPECT_EQ(a, read_file(dir / "b.exr"));
    // OpenEXR's optional time stamp must not be there.
    EXPECT_EQ(a.find("capDate"), std::string::npos);
}

TEST(ExrIo, SameBytesOnOneAndTwoThreads) {
    // A frame of many ZIP line blocks (16 rows each), which OpenEXR compresses on the
    // arena's threads: the bytes must not depend on how many there are.
    Frame frame(64, 200);
    std::span<float> z = frame.add_float("Z", "m", "z-depth");
    std::span<std::uint32_t> id = frame.add_uint("instance", "", "instance id");
    for (std::size_t i = 0; i < z.size(); ++i) {
        z[i] = static_cast<float>(std::sin(0.001 * static_cast<double>(i * i)));
        id[i] = static_cast<std::uint32_t>((i * 2654435761u) >> 20);
    }
    ScratchDir dir;
    tbb::task_arena(1).execute([&] { write_exr(frame, dir / "one.exr"); });
    tbb::task_arena(2).execute([&] { write_exr(frame, dir / "two.exr"); });
    const std::string one = read_file(dir / "one.exr");
    EXPECT_GT(one.size(), 20000u);  // not compressed to nothing: the blocks carry data
    EXPECT_EQ(one, read_file(dir / "two.exr"));
}

TEST(ExrIo, HeaderCarriesMetadataAndUnitsAsDocumented) {
    ScratchDir dir;
    write_exr(example_frame(), dir / "f.exr");
    const std::string bytes = read_file(dir / "f.exr");
    EXPECT_NE(bytes.find("depthsim/metadata"), std::string::npos);
    EXPECT_NE(bytes.find("depthsim/unit/Z"), std::string::npos);
    EXPECT_NE(bytes.find("depthsim/unit/P.X"), std::string::npos);
    EXPECT_EQ(bytes.find("depthsim/unit/instance"), std::string::npos);  // empty unit: none
    EXPECT_NE(bytes.find(example_frame().metadata().dump()), std::string::npos);
}

TEST(ExrIo, FileIsReadableByOpenImageIo) {
    ScratchDir dir;
    Frame frame(3, 2);
    std::span<float> y = frame.add_float("Y", "", "");
    for (std::size_t i = 0; i < y.size(); ++i) y[i] = 0.5f + 10.0f * i;
    y[4] = kInf;
    write_exr(frame, dir / "f.exr");
    const ImageF image = read_image(dir / "f.exr");
    ASSERT_EQ(image.width, 3);
    ASSERT_EQ(image.height, 2);
    ASSERT_EQ(image.channels, 1);
    EXPECT_EQ(image.bits, 32);
    EXPECT_EQ(image.pixels, std::vector<float>(y.begin(), y.end()));
}

TEST(ExrIo, LongChannelNamesRoundTrip) {
    // "depthsim/unit/<name>" is longer than OpenEXR's 31-character short-name limit.
    ScratchDir dir;
    Frame frame(2, 2);
    const std::string name = "a_long_channel_name_for_long_attribute_names";
    frame.add_float(name, "px", "disparity", 3.0f);
    write_exr(frame, dir / "f.exr");
    const Frame back = read_exr(dir / "f.exr");
    ASSERT_NE(back.find(name), nullptr);
    EXPECT_EQ(back.find(name)->unit, "px");
    EXPECT_EQ(back.floats(name)[3], 3.0f);
}

TEST(ExrIo, WriteLeavesOnlyTheTargetFile) {
    ScratchDir dir;
    write_exr(example_frame(), dir / "out/cam/000000.exr");
    EXPECT_TRUE(fs::is_regular_file(dir / "out/cam/000000.exr"));
    EXPECT_EQ(dir.file_count(), 1);
}

TEST(ExrIo, FailedWriteLeavesNoTemporaryAndDirectoryAtTargetUntouched) {
    ScratchDir dir;
    dir.write("000000.exr/keep.txt", "keep");
    const fs::path target = dir / "000000.exr";
    EXPECT_EQ(testing::message_of<IoError>([&] { write_exr(example_frame(), target); }),
              target.string() + ": cannot write: Is a directory");
    EXPECT_EQ(dir.file_count(), 1);
    EXPECT_EQ(read_file(target / "keep.txt"), "keep");
}

TEST(ExrIo, FailedWriteIntoFileAsDirectoryNamesPath) {
    ScratchDir dir;
    dir.write("out", "not a directory");
    const fs::path target = dir / "out/000000.exr";
    EXPECT_THAT(testing::message_of<IoError>([&] { write_exr(example_frame(), target); }),
                StartsWith(target.string() + ": cannot write: "));
    EXPECT_EQ(dir.file_count(), 1);
    EXPECT_EQ(read_file(dir / "out"), "not a directory");
}

TEST(ExrIo, FailedEncodeLeavesExistingFileUntouched) {
    ScratchDir dir;
    const fs::path target = dir.write("000000.exr", "previous frame");
    Frame frame(2, 2);
    frame.add_float("", "", "");  // OpenEXR refuses an empty channel name
    EXPECT_THAT(testing::message_of<IoError>([&] { write_exr(frame, target); }),
                StartsWith(target.string() + ": cannot write EXR: "));
    EXPECT_EQ(read_file(target), "previous frame");
    EXPECT_EQ(dir.file_count(), 1);
}

TEST(ExrIo, RefusesChannelNamesOpenExrWouldTruncate) {
    ScratchDir dir;
    Frame frame(2, 2);
    frame.add_float(std::string(235, 'a'), "", "");  // 21 + 235 > 255 for depthsim/description/
    EXPECT_THAT(testing::message_of<IoError>([&] { write_exr(frame, dir / "f.exr"); }),
                HasSubstr("has 235 characters, at most 234 fit"));
    EXPECT_EQ(dir.file_count(), 0);
    Frame fits(2, 2);
    fits.add_float(std::string(234, 'a'), "", "longest name that fits");
    write_exr(fits, dir / "g.exr");
    EXPECT_EQ(read_exr(dir / "g.exr").channels()[0].name, std::string(234, 'a'));
    EXPECT_EQ(read_exr(dir / "g.exr").channels()[0].description, "longest name that fits");
}

TEST(ExrIo, MissingFileThrowsNamingPath) {
    ScratchDir dir;
    const fs::path path = dir / "missing.exr";
    EXPECT_EQ(testing::message_of<IoError>([&] { read_exr(path); }),
              path.string() + ": cannot read EXR: No such file or directory");
}

TEST(ExrIo, GarbageBytesThrowNamingPath) {
    ScratchDir dir;
    const fs::path path = dir.write("garbage.exr", "this is not an OpenEXR file at all");
    EXPECT_THAT(testing::message_of<IoError>([&] { read_exr(path); }),
                StartsWith(path.string() + ": cannot read EXR: "));
}

TEST(ExrIo, TruncatedFileThrowsNamingPath) {
    ScratchDir dir;
    Frame frame(64, 64);
    std::span<float> z = frame.add_float("Z", "m", "");
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = std::sin(0.37f * i);  // poorly compressible
    write_exr(frame, dir / "full.exr");
    const std::string bytes = read_file(dir / "full.exr");
    const fs::path path = dir.write("cut.exr", bytes.substr(0, bytes.size() / 2));
    EXPECT_THAT(testing::message_of<IoError>([&] { read_exr(path); }),
                StartsWith(path.string() + ": cannot read EXR: "));
}

// A minimal uncompressed scanline EXR written byte by byte from the OpenEXR file-layout
// document, so that reading is checked against files this project did not write.
struct RawChannel {
    std::string name;                 // channels must be given in alphabetical order
    int pixel_type;                   // 0 UINT, 1 HALF, 2 FLOAT
    std::vector<std::uint32_t> bits;  // one raw sample per pixel (16 bits used for HALF)
};

class ExrBytes {
  public:
    void u8(std::uint8_t v) { m_s.push_back(static_cast<char>(v)); }
    void i32(std::uint32_t v) {
        for (int k = 0; k < 4; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
    }
    void u64(std::uint64_t v) {
        for (int k = 0; k < 8; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
    }
    void f32(float v) { i32(std::bit_cast<std::uint32_t>(v)); }
    void str(const std::string& s) { m_s.append(s).push_back('\0'); }
    void attribute(const std::string& name, const std::string& type, const ExrBytes& value) {
        str(name);
        str(type);
        i32(static_cast<std::uint32_t>(value.m_s.size()));
        m_s += value.m_s;
    }
    void append(const ExrBytes& other) { m_s += other.m_s; }
    std::size_t size() const { return m_s.size(); }
    const std::string& bytes() const { return m_s; }

  private:
    std::string m_s;
};

std::string raw_exr(int x0, int y0, int width, int height,
                    const std::vector<RawChannel>& channels) {
    ExrBytes header;
    header.i32(20000630);  // magic number
    header.i32(2);         // version 2, single-part scanline, short names
    ExrBytes chlist;
    for (const RawChannel& c : channels) {
        chlist.str(c.name);
        chlist.i32(static_cast<std::uint32_t>(c.pixel_type));
        chlist.i32(0);  // pLinear and three reserved bytes
        chlist.i32(1);  // x sampling
        chlist.i32(1);  // y sampling
    }
    chlist.u8(0);
    header.attribute("channels", "chlist", chlist);
    ExrBytes compression;
    compression.u8(0);  // NO_COMPRESSION: one scanline per chunk
    header.attribute("compression", "compression", compression);
    ExrBytes window;
    for (int v : {x0, y0, x0 + width - 1, y0 + height - 1})
        window.i32(static_cast<std::uint32_t>(v));
    header.attribute("dataWindow", "box2i", window);
    header.attribute("displayWindow", "box2i", window);
    ExrBytes line_order;
    line_order.u8(0);  // INCREASING_Y
    header.attribute("lineOrder", "lineOrder", line_order);
    ExrBytes one;
    one.f32(1.0f);
    header.attribute("pixelAspectRatio", "float", one);
    ExrBytes centre;
    centre.f32(0.0f);
    centre.f32(0.0f);
    header.attribute("screenWindowCenter", "v2f", centre);
    header.attribute("screenWindowWidth", "float", one);
    header.u8(0);  // end of header

    std::vector<ExrBytes> chunks(height);
    for (int y = 0; y < height; ++y) {
        ExrBytes data;
        for (const RawChannel& c : channels) {
            for (int x = 0; x < width; ++x) {
                const std::uint32_t v = c.bits[y * width + x];
                if (c.pixel_type == 1) {
                    data.u8(static_cast<std::uint8_t>(v));
                    data.u8(static_cast<std::uint8_t>(v >> 8));
                } else {
                    data.i32(v);
                }
            }
        }
        chunks[y].i32(static_cast<std::uint32_t>(y0 + y));
        chunks[y].i32(static_cast<std::uint32_t>(data.size()));
        chunks[y].append(data);
    }
    ExrBytes file = header;
    std::uint64_t offset = header.size() + 8u * height;
    for (const ExrBytes& chunk : chunks) {
        file.u64(offset);
        offset += chunk.size();
    }
    for (const ExrBytes& chunk : chunks) file.append(chunk);
    return file.bytes();
}

TEST(ExrIo, ReadsHalfChannelsAsFloatFromForeignFile) {
    ScratchDir dir;
    // HALF bit patterns and the floats they stand for (IEEE 754 binary16).
    const std::vector<std::uint32_t> half = {0x3C00, 0xC000, 0x3800, 0x7C00, 0x7BFF, 0x0001};
    const std::vector<float> want = {1.0f, -2.0f, 0.5f, kInf, 65504.0f, 0x1p-24f};
    const std::vector<std::uint32_t> ids = {0, 1, 2, 0xFFFFFFFFu, 4, 5};
    const fs::path path =
        dir.write("foreign.exr", raw_exr(0, 0, 3, 2, {{"Y", 1, half}, {"id", 0, ids}}));
    const Frame frame = read_exr(path);
    ASSERT_EQ(frame.width(), 3);
    ASSERT_EQ(frame.height(), 2);
    ASSERT_EQ(frame.channels().size(), 2u);
    EXPECT_EQ(frame.channels()[0].name, "Y");  // no depthsim/channels: alphabetical
    EXPECT_EQ(frame.channels()[0].unit, "");
    const auto y = frame.floats("Y");
    EXPECT_EQ(std::vector<float>(y.begin(), y.end()), want);  // HALF to float is exact
    const auto id = frame.uints("id");
    EXPECT_EQ(std::vector<std::uint32_t>(id.begin(), id.end()), ids);
    EXPECT_EQ(frame.metadata(), nlohmann::json::object());
}

TEST(ExrIo, RejectsDataWindowNotAtOrigin) {
    ScratchDir dir;
    const std::vector<std::uint32_t> floats(4, std::bit_cast<std::uint32_t>(1.0f));
    const fs::path path = dir.write("offset.exr", raw_exr(2, 3, 2, 2, {{"Y", 2, floats}}));
    EXPECT_EQ(testing::message_of<IoError>([&] { read_exr(path); }),
              path.string() +
                  ": cannot read EXR: data window starts at (2, 3); only (0, 0) is supported");
    // The same layout at the origin is read, so the rejection is about the window alone.
    const fs::path origin = dir.write("origin.exr", raw_exr(0, 0, 2, 2, {{"Y", 2, floats}}));
    const Frame at_origin = read_exr(origin);
    EXPECT_EQ(at_origin.floats("Y")[3], 1.0f);
}

}  // namespace
}  // namespace depthsim::sim
