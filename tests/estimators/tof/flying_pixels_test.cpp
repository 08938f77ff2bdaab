// The flying-pixel rule (estimators/tof/flying_pixels.h) on small synthetic range images:
// mixed values between two surfaces go; surfaces, gentle slopes, thin objects, isolated
// pixels and invalid pixels stay; a grazing surface goes too (the documented failure).

#include "estimators/tof/flying_pixels.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace depthsim::estimators::tof {
namespace {

constexpr int kW = 9;
constexpr int kH = 7;

struct Image {
    std::vector<double> range = std::vector<double>(kW * kH, 0.0);
    std::vector<std::uint8_t> valid = std::vector<std::uint8_t>(kW * kH, 1);
    double& at(int x, int y) { return range[static_cast<std::size_t>(y) * kW + x]; }
    std::vector<std::uint8_t> flying(double threshold_m) const {
        return find_flying_pixels(range, valid, kW, kH, threshold_m);
    }
};

int count(const std::vector<std::uint8_t>& flags) {
    int n = 0;
    for (std::uint8_t f : flags) n += f;
    return n;
}

TEST(FlyingPixels, RemovesTheMixedColumnOfAStepEdgeOnly) {
    Image im;
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) im.at(x, y) = x < 4 ? 1.0 : x == 4 ? 2.0 : 3.0;
    }
    const std::vector<std::uint8_t> flying = im.flying(0.1);
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) {
            EXPECT_EQ(flying[static_cast<std::size_t>(y) * kW + x], x == 4 ? 1 : 0)
                << x << ", " << y;
        }
    }
    // The mixed value is 1 m from either side: a threshold of 1 m keeps it.
    EXPECT_EQ(count(im.flying(1.0)), 0);
}

TEST(FlyingPixels, KeepsGentleSlopesThinObjectsAndPixelsWithoutNeighbours) {
    Image slope;
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) slope.at(x, y) = 1.0 + 0.05 * x + 0.03 * y;
    }
    // Diagonals change by 0.08 m per pixel, below T.
    EXPECT_EQ(count(slope.flying(0.1)), 0);
    // The documented failure mode: a surface changing by more than T per pixel goes too
    // (every pixel with both neighbours on a line, i.e. the interior columns).
    Image grazing;
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) grazing.at(x, y) = 1.0 + 0.5 * x;
    }
    EXPECT_EQ(count(grazing.flying(0.1)), (kW - 2) * kH);

    Image wire;  // a one-pixel-wide foreground column in front of a wall
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) wire.at(x, y) = x == 4 ? 1.0 : 3.0;
    }
    EXPECT_EQ(count(wire.flying(0.1)), 0);  // nothing nearer than the wire

    Image lonely;  // a mixed value whose every line has an invalid end
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) lonely.at(x, y) = x < 4 ? 1.0 : 3.0;
    }
    lonely.at(4, 3) = 2.0;
    for (int x = 3; x <= 5; ++x) lonely.valid[2 * kW + x] = 0;  // the row above
    lonely.valid[3 * kW + 5] = 0;                               // the right neighbour
    EXPECT_EQ(lonely.flying(0.1)[3 * kW + 4], 0);
    lonely.valid[3 * kW + 5] = 1;
    EXPECT_EQ(lonely.flying(0.1)[3 * kW + 4], 1);  // the horizontal line is back
}

TEST(FlyingPixels, IgnoresInvalidPixelsAndNeverFlagsThem) {
    Image im;
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) im.at(x, y) = x < 4 ? 1.0 : x == 4 ? 2.0 : 3.0;
    }
    for (int y = 0; y < kH; ++y) im.valid[static_cast<std::size_t>(y) * kW + 4] = 0;
    EXPECT_EQ(count(im.flying(0.1)), 0);
    // An invalid far side: the mixed column no longer lies between two valid surfaces.
    Image half = im;
    for (int y = 0; y < kH; ++y) {
        half.valid[static_cast<std::size_t>(y) * kW + 4] = 1;
        for (int x = 5; x < kW; ++x) half.valid[static_cast<std::size_t>(y) * kW + x] = 0;
    }
    EXPECT_EQ(count(half.flying(0.1)), 0);
}

}  // namespace
}  // namespace depthsim::estimators::tof
