// The checks made on an EXR file's header before OpenEXR reads it: each claim a small
// corrupt file can make OpenEXR allocate for is refused with its reason, and real files of
// every layout pass (tests/estimators/scoring/real_world_files_test.cpp reads them).

#include "sim/exr_header_check.h"

#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/frame.h"
#include "tests/support/error_message.h"
#include "tests/support/fuzz_regressions.h"
#include "tests/support/scoped_memory_limit.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

namespace depthsim::sim {
namespace {

using depthsim::testing::message_of;

// The values' bytes, one after the other (little-endian, as EXR stores them).
template <class... T>
std::string packed(T... values) {
    std::string bytes;
    (bytes.append(reinterpret_cast<const char*>(&values), sizeof(T)), ...);
    return bytes;
}

// A channel list of one float channel "Z": its name, then type FLOAT, pLinear and 3
// reserved bytes, x and y sampling; an empty name ends the list.
std::string one_channel_list() {
    return std::string("Z") + '\0' +
           packed(std::int32_t{2}, std::int32_t{0}, std::int32_t{1}, std::int32_t{1}) + '\0';
}

// An EXR header assembled by hand (OpenEXR's "File Layout": magic, version, then
// attributes as name\0 type\0 int32 size and value, ending in \0), little-endian.
class HeaderBytes {
  public:
    explicit HeaderBytes(std::uint32_t version = 2) {
        m_bytes = std::string("\x76\x2f\x31\x01", 4) + packed(version);
    }
    void attribute(const std::string& name, const std::string& type, std::int32_t size,
                   const std::string& value) {
        m_bytes += name + '\0' + type + '\0' + packed(size) + value;
    }
    // One float channel "Z", and a data window of width x height at (0, 0).
    void image(std::int32_t width, std::int32_t height, unsigned char compression = 0) {
        const std::string chlist = one_channel_list();
        attribute("channels", "chlist", static_cast<std::int32_t>(chlist.size()), chlist);
        attribute("compression", "compression", 1, packed(compression));
        attribute("dataWindow", "box2i", 16,
                  packed(std::int32_t{0}, std::int32_t{0}, width - 1, height - 1));
    }
    void end_header() { m_bytes += '\0'; }
    void zeros(std::size_t n) { m_bytes.append(n, '\0'); }
    const std::string& bytes() const { return m_bytes; }

  private:
    std::string m_bytes;
};

const std::filesystem::path kPath = "t.exr";

std::string refusal(const std::string& bytes) {
    return message_of<IoError>([&] { check_exr_header(kPath, bytes); });
}

TEST(ExrHeaderCheck, AFileDepthsimWritesPasses) {
    const testing::ScratchDir dir;
    Frame frame(4, 3);
    frame.add_float("Z", "m", "depth", 1.5f);
    const auto path = dir / "f.exr";
    write_exr(frame, path);
    const std::string bytes = read_file_bytes(path, "EXR");
    EXPECT_NO_THROW(check_exr_header(path, bytes));
    // A 4 x 3 ZIP file has one chunk: one 8-byte offset after the header, then the chunk.
    EXPECT_NO_THROW(read_exr(path));
}

TEST(ExrHeaderCheck, StringVectorEntryLongerThanTheFileIsRefused) {
    HeaderBytes h;
    h.image(4, 3);
    h.attribute("names", "stringvector", 8, packed(std::int32_t{1000000000}) + "abcd");
    h.end_header();
    h.zeros(64);
    EXPECT_EQ(refusal(h.bytes()),
              "t.exr: cannot read EXR: attribute 'names' claims 1000000000 bytes, 69 remain");
}

TEST(ExrHeaderCheck, PreviewLargerThanTheFileIsRefused) {
    HeaderBytes h;
    h.image(4, 3);
    h.attribute("preview", "preview", 8, packed(std::uint32_t{30000}, std::uint32_t{30000}));
    h.end_header();
    h.zeros(64);
    EXPECT_EQ(refusal(h.bytes()),
              "t.exr: cannot read EXR: attribute 'preview' claims 30000 x 30000 pixels of 4 "
              "bytes, 65 remain");
    // 2^31 x 2^31 pixels of 4 bytes is 2^64 bytes, which must not wrap to 0 and pass.
    HeaderBytes wrap;
    wrap.image(4, 3);
    wrap.attribute("preview", "preview", 8, packed(std::uint32_t{1} << 31, std::uint32_t{1} << 31));
    wrap.end_header();
    wrap.zeros(64);
    EXPECT_EQ(refusal(wrap.bytes()),
              "t.exr: cannot read EXR: attribute 'preview' claims 2147483648 x 2147483648 pixels "
              "of 4 bytes, 65 remain");
}

// OpenEXR reads a channel list up to its empty name, whatever size it declares, so the walk
// does too: here the list declares 4 bytes, and the string after it claims 1.6 GB.
TEST(ExrHeaderCheck, AttributesAreWalkedAsOpenExrReadsThem) {
    HeaderBytes h;
    h.attribute("channels", "chlist", 4, one_channel_list());
    h.attribute("note", "string", 1600000000, "x");
    h.end_header();
    EXPECT_EQ(refusal(h.bytes()),
              "t.exr: cannot read EXR: attribute 'note' claims 1600000000 bytes, 2 remain");
    // The two inputs the fuzz targets found this way (tests/fuzz/regressions).
    const auto path = testing::fuzz_regression("exr", "chlist_then_string_claims_1677721640.exr");
    EXPECT_EQ(message_of<IoError>([&] { read_exr(path); }),
              path.string() +
                  ": cannot read EXR: attribute 'depthsim/description/N.X' claims 1677721640 "
                  "bytes, 3469 remain");
}

// A window of 1 x 2^20 pixels without compression has 2^20 one-line chunks, whose 8 MiB of
// offsets OpenEXR allocates before reading them; the file holds 64 bytes.
TEST(ExrHeaderCheck, OffsetTableLongerThanTheFileIsRefused) {
    HeaderBytes h;
    h.image(1, 1 << 20);
    h.end_header();
    h.zeros(64);
    EXPECT_EQ(refusal(h.bytes()),
              "t.exr: cannot read EXR: the header(s) need 1048576 chunk offsets (8388608 "
              "bytes), but only 64 bytes follow them");
    // With ZIP (16 lines a chunk) a 4 x 32 window has 2 chunks: 16 bytes of offsets fit.
    HeaderBytes zip;
    zip.image(4, 32, 3);
    zip.end_header();
    zip.zeros(16);
    EXPECT_NO_THROW(check_exr_header(kPath, zip.bytes()));
}

TEST(ExrHeaderCheck, TileAbove2To26SamplesIsRefused) {
    HeaderBytes h(2 | 0x200);  // single-part tiled
    h.image(16, 16);
    // x and y size, then the level and rounding mode (one level).
    h.attribute("tiles", "tiledesc", 9,
                packed(std::uint32_t{65536}, std::uint32_t{65536}, std::uint8_t{0}));
    h.end_header();
    h.zeros(64);
    EXPECT_EQ(refusal(h.bytes()),
              "t.exr: cannot read EXR: unsupported tile size 65536x65536 with 1 channels");
}

TEST(ExrHeaderCheck, DecodedFrameAboveTheMemoryLimitIsRefused) {
    HeaderBytes h;
    h.image(1024, 1024, 3);  // ZIP: 64 chunks
    h.end_header();
    h.zeros(64 * 8);
    {
        const testing::ScopedMemoryLimit limit(std::uint64_t{1} << 20);
        EXPECT_EQ(refusal(h.bytes()),
                  "t.exr: cannot read EXR: decoding needs an estimated 4.0 MiB (1024x1024 pixels, "
                  "1 channels of 4 bytes), above the memory limit of 1.0 MiB (raise it with "
                  "--memory-limit)");
    }
    EXPECT_NO_THROW(check_exr_header(kPath, h.bytes()));  // under the default limit
}

}  // namespace
}  // namespace depthsim::sim
