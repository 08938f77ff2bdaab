// Middlebury .flo and KITTI flow PNG (sim/flow_io.h): the bytes of the format, a round
// trip with unknown flow, KITTI's encoding, and every malformed .flo refused with a reason.

#include "sim/flow_io.h"

#include "sim/atomic_file.h"
#include "sim/error.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace depthsim::sim {
namespace {

using ::testing::HasSubstr;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(FlowIo, FloBytesAreTheMiddleburyLayout) {
    const testing::ScratchDir dir;
    const std::vector<float> u{1.5f, -2.0f, kNaN}, v{0.25f, 3.0f, 1.0f};
    write_flo(dir / "f.flo", 3, 1, u, v);
    const std::string bytes = read_file_bytes(dir / "f.flo");
    ASSERT_EQ(bytes.size(), 12u + 3 * 8);
    EXPECT_EQ(bytes.substr(0, 4), "PIEH");
    std::int32_t w = 0, h = 0;
    std::memcpy(&w, bytes.data() + 4, 4);
    std::memcpy(&h, bytes.data() + 8, 4);
    EXPECT_EQ(w, 3);
    EXPECT_EQ(h, 1);
    float second_u = 0.0f, last_v = 0.0f;
    std::memcpy(&second_u, bytes.data() + 12 + 8, 4);
    std::memcpy(&last_v, bytes.data() + 12 + 16 + 4, 4);
    EXPECT_EQ(second_u, -2.0f);
    EXPECT_EQ(last_v, kUnknownFlow);  // a NaN component makes the pixel unknown
}

TEST(FlowIo, FloRoundTripsWithUnknownFlowAsNaN) {
    const testing::ScratchDir dir;
    std::vector<float> u(6), v(6);
    for (int i = 0; i < 6; ++i) {
        u[i] = 0.5f * i - 1.0f;
        v[i] = -0.25f * i;
    }
    u[4] = kNaN;
    write_flo(dir / "f.flo", 3, 2, u, v);
    const FlowField field = read_flo(dir / "f.flo");
    EXPECT_EQ(field.width, 3);
    EXPECT_EQ(field.height, 2);
    for (int i = 0; i < 6; ++i) {
        if (i == 4) {
            EXPECT_TRUE(std::isnan(field.u[i]) && std::isnan(field.v[i]));
        } else {
            EXPECT_EQ(field.u[i], u[i]);
            EXPECT_EQ(field.v[i], v[i]);
        }
    }
}

TEST(FlowIo, MalformedFloFilesAreRefusedWithTheReason) {
    const testing::ScratchDir dir;
    const auto error = [&](const std::string& bytes) {
        write_file_atomic(dir / "bad.flo", bytes);
        try {
            read_flo(dir / "bad.flo");
        } catch (const IoError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    const auto header = [](const char* tag, std::int32_t w, std::int32_t h) {
        std::string s(12, '\0');
        std::memcpy(s.data(), tag, 4);
        std::memcpy(s.data() + 4, &w, 4);
        std::memcpy(s.data() + 8, &h, 4);
        return s;
    };
    EXPECT_THAT(error("PIE"), HasSubstr("bad.flo: cannot read .flo: the file has 3 bytes"));
    EXPECT_THAT(error(header("PIEX", 1, 1) + std::string(8, '\0')),
                HasSubstr("does not start with the tag PIEH"));
    EXPECT_THAT(error(header("PIEH", 0, 5)), HasSubstr("width and height must be in [1, "));
    EXPECT_THAT(error(header("PIEH", -3, 5)), HasSubstr("found -3 x 5"));
    EXPECT_THAT(error(header("PIEH", 1 << 20, 1 << 20)), HasSubstr("the file has 12"));
    EXPECT_THAT(error(header("PIEH", 2, 2) + std::string(31, '\0')),
                HasSubstr("a 2 x 2 field needs 44 bytes, the file has 43"));
    EXPECT_THAT(error("x"), HasSubstr("cannot read .flo"));
}

TEST(FlowIo, KittiSamplesAre64UPlus2To15WithAValidBit) {
    const std::vector<float> u{1.0f, -0.5f, 600.0f, kNaN, 2.0f};
    const std::vector<float> v{-2.0f, 0.015625f, 0.0f, 0.0f, 1.0f};
    const std::vector<float> valid{1.0f, 1.0f, 1.0f, 1.0f, 0.0f};
    const auto s = kitti_flow_samples(u, v, valid);
    ASSERT_EQ(s.size(), 15u);
    EXPECT_EQ(s[0], 32768 + 64);
    EXPECT_EQ(s[1], 32768 - 128);
    EXPECT_EQ(s[2], 1);
    EXPECT_EQ(s[3], 32768 - 32);
    EXPECT_EQ(s[4], 32768 + 1);
    // Beyond 16 bits, unknown, or not valid: all zero, the valid bit clear.
    for (int k = 6; k < 15; ++k) EXPECT_EQ(s[k], 0) << k;
}

}  // namespace
}  // namespace depthsim::sim
