#include "estimators/scoring/report_png.h"

#include "tests/estimators/scoring/report_case.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace depthsim::estimators::scoring {
namespace {

using depthsim::testing::base64_decode;

TEST(Base64, MatchesTheTestVectorsOfRfc4648) {
    // RFC 4648 section 10.
    EXPECT_EQ(base64_encode(""), "");
    EXPECT_EQ(base64_encode("f"), "Zg==");
    EXPECT_EQ(base64_encode("fo"), "Zm8=");
    EXPECT_EQ(base64_encode("foo"), "Zm9v");
    EXPECT_EQ(base64_encode("foob"), "Zm9vYg==");
    EXPECT_EQ(base64_encode("fooba"), "Zm9vYmE=");
    EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
}

TEST(Base64, EveryByteValueRoundTrips) {
    std::string bytes;
    for (int i = 0; i < 256; ++i) bytes += static_cast<char>(i);
    bytes += bytes.substr(0, 2);  // 258 bytes: ends with a partial group
    const std::string encoded = base64_encode(bytes);
    EXPECT_EQ(encoded.find_first_not_of(
                  "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/="),
              std::string::npos);
    std::vector<std::uint8_t> decoded;
    ASSERT_TRUE(base64_decode(encoded, decoded));
    EXPECT_EQ(std::string(decoded.begin(), decoded.end()), bytes);
}

TEST(PngDataUri, DecodesBackToTheSamePixels) {
    const int w = 13, h = 7;
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
    for (std::size_t i = 0; i < rgb.size(); ++i)
        rgb[i] = static_cast<std::uint8_t>((i * 71 + 5) % 256);
    const std::string uri = png_data_uri(w, h, 3, rgb);
    const std::string prefix = "data:image/png;base64,";
    ASSERT_EQ(uri.compare(0, prefix.size(), prefix), 0) << uri.substr(0, 40);
    std::vector<std::uint8_t> png;
    ASSERT_TRUE(base64_decode(uri.substr(prefix.size()), png));
    const cv::Mat bgr = cv::imdecode(png, cv::IMREAD_UNCHANGED);  // an independent PNG decoder
    ASSERT_EQ(bgr.cols, w);
    ASSERT_EQ(bgr.rows, h);
    ASSERT_EQ(bgr.type(), CV_8UC3);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
            const std::size_t i = 3 * (static_cast<std::size_t>(y) * w + x);
            EXPECT_EQ(c[2], rgb[i]) << x << "," << y;
            EXPECT_EQ(c[1], rgb[i + 1]) << x << "," << y;
            EXPECT_EQ(c[0], rgb[i + 2]) << x << "," << y;
        }
    }
}

}  // namespace
}  // namespace depthsim::estimators::scoring
