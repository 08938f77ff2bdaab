// Reading grey maps stored in colour or with alpha (sim/grey_image.h): what is accepted, and
// the exact refusal for unequal channels, alpha that is not opaque and other channel counts.

#include "sim/grey_image.h"

#include "sim/error.h"
#include "tests/support/error_message.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace depthsim::sim {
namespace {

ImageF make(int width, int height, int channels, int bits, bool is_float,
            std::vector<float> pixels) {
    ImageF image;
    image.width = width;
    image.height = height;
    image.channels = channels;
    image.bits = bits;
    image.is_float = is_float;
    image.pixels = std::move(pixels);
    return image;
}

std::string message_of(const ImageF& image) {
    return testing::message_of<Error>([&] { grey_from_image(image, "f.png"); });
}

TEST(GreyImage, OneChannelIsUnchanged) {
    const ImageF grey = grey_from_image(make(2, 1, 1, 8, false, {3, 4}), "f.png");
    EXPECT_EQ(grey.channels, 1);
    EXPECT_EQ(grey.pixels, (std::vector<float>{3, 4}));
    EXPECT_EQ(grey.bits, 8);
}

TEST(GreyImage, SixteenBitGreyAlphaNeedsAlpha65535) {
    const ImageF grey = grey_from_image(make(2, 1, 2, 16, false, {0, 65535, 700, 65535}), "f.png");
    EXPECT_EQ(grey.pixels, (std::vector<float>{0, 700}));
    EXPECT_EQ(message_of(make(2, 1, 2, 16, false, {0, 65535, 700, 65534})),
              "f.png: alpha (channel 2) must be opaque (65535) at every pixel to read the image as "
              "grey, found 65534 at pixel (1, 0) (x, y from the top left); transparency has no "
              "agreed meaning in a map (remove the alpha channel)");
}

TEST(GreyImage, FloatRgbaWithEqualChannelsAndNan) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const ImageF grey =
        grey_from_image(make(2, 1, 4, 32, true, {nan, nan, nan, 1, 2.5f, 2.5f, 2.5f, 1}), "f.exr");
    ASSERT_EQ(grey.pixels.size(), 2u);
    EXPECT_TRUE(std::isnan(grey.pixels[0]));  // NaN = NaN: all three are "no value"
    EXPECT_EQ(grey.pixels[1], 2.5f);
    // Float alpha is opaque at 1; 0.5 is refused even when R = G = B.
    EXPECT_EQ(message_of(make(1, 2, 4, 32, true, {1, 1, 1, 1, 2, 2, 2, 0.5f})),
              "f.png: alpha (channel 4) must be opaque (1) at every pixel to read the image as "
              "grey, found 0.5 at pixel (0, 1) (x, y from the top left); transparency has no "
              "agreed meaning in a map (remove the alpha channel)");
}

TEST(GreyImage, RefusesUnequalChannelsAndOtherCounts) {
    EXPECT_EQ(message_of(make(2, 2, 4, 8, false,
                              {1, 1, 1, 255, 2, 2, 2, 255, 3, 3, 3, 255, 4, 4, 5, 255})),
              "f.png: expected a grey image stored as RGBA with R = G = B at every pixel, found R "
              "4, G 4, B 5 at pixel (1, 1) (x, y from the top left)");
    EXPECT_EQ(message_of(make(1, 1, 5, 8, false, {1, 1, 1, 1, 1})),
              "f.png: expected a grey image (1 channel; or grey + alpha, RGB or RGBA with R = G = "
              "B), got 5 channels");
}

}  // namespace
}  // namespace depthsim::sim
