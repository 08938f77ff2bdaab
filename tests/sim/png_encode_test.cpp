#include "sim/error.h"
#include "sim/png_io.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace depthsim::sim {
namespace {

std::vector<std::uint8_t> pattern(std::size_t n) {
    std::vector<std::uint8_t> p(n);
    for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>((i * 53 + 7) % 256);
    return p;
}

TEST(EncodePng, DecodesBackToTheSamePixelsWithOpenCv) {
    // OpenCV's libpng decoder is independent of the OpenImageIO encoder under test.
    const int w = 9, h = 4;
    for (const int channels : {1, 3, 4}) {
        const std::vector<std::uint8_t> pixels =
            pattern(static_cast<std::size_t>(w) * h * channels);
        const std::vector<std::uint8_t> png = encode_png(w, h, channels, pixels);
        const cv::Mat decoded = cv::imdecode(png, cv::IMREAD_UNCHANGED);
        ASSERT_EQ(decoded.cols, w) << channels;
        ASSERT_EQ(decoded.rows, h) << channels;
        ASSERT_EQ(decoded.channels(), channels);
        ASSERT_EQ(decoded.depth(), CV_8U);
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                for (int c = 0; c < channels; ++c) {
                    // OpenCV stores colour as BGR(A): swap red and blue back.
                    const int cv_c = channels >= 3 && c < 3 ? 2 - c : c;
                    EXPECT_EQ(decoded.ptr<std::uint8_t>(y)[x * channels + cv_c],
                              pixels[(static_cast<std::size_t>(y) * w + x) * channels + c])
                        << channels << " channels, pixel " << x << "," << y << " sample " << c;
                }
            }
        }
    }
}

TEST(EncodePng, GivesTheBytesWritePngWrites) {
    depthsim::testing::ScratchDir dir;
    const std::vector<std::uint8_t> pixels = pattern(5 * 3 * 3);
    write_png(dir / "a.png", 5, 3, 3, pixels);
    const std::vector<std::uint8_t> png = encode_png(5, 3, 3, pixels);
    EXPECT_EQ(depthsim::testing::read_file(dir / "a.png"), std::string(png.begin(), png.end()));
    EXPECT_EQ(encode_png(5, 3, 3, pixels), png);  // no timestamp: the same bytes every time
}

TEST(EncodePng, RejectsAShapeThatDoesNotMatchThePixels) {
    const std::vector<std::uint8_t> pixels(10);
    EXPECT_THROW(encode_png(2, 2, 3, pixels), InternalError);
    EXPECT_THROW(encode_png(0, 2, 3, pixels), InternalError);
}

}  // namespace
}  // namespace depthsim::sim
