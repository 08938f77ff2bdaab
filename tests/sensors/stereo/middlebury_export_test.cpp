// The Middlebury 2014 export, rendered through the CLI: its PFMs round-trip through
// our reader and read the same with OpenCV, its PNGs read with OpenCV hold the raw
// image and the occlusion classes, calib.txt parses back to the rig; and a failed
// scene leaves no export behind.

#include "sim/exr_io.h"
#include "sim/pfm_io.h"
#include "tests/support/stereo_test_scene.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>
#include <sstream>

namespace depthsim::sensors {
namespace {

namespace fs = std::filesystem;
using namespace stereo_test;

constexpr int kW = 40, kH = 30;
constexpr double kF = 35.0;
constexpr double kBaseline = 0.15;

std::string export_scene() {
    const std::string objects =
        plane_at(3.0, 100.0, 0.0, R"({"texture": {"type": "checker", "period": 0.01}})") +
        R"(, {"shape": "sphere", "radius_m": 0.25, "transform": {"translation_m": [0.1, 0, 1.5]}})";
    return scene_json(
        objects, rig_block(kW, kH, kF, kBaseline, R"("middlebury": true, "exposure_s": 0.003)"));
}

std::map<std::string, std::string> parse_calib(const std::string& text) {
    std::map<std::string, std::string> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        const auto eq = line.find('=');
        if (eq != std::string::npos) out[line.substr(0, eq)] = line.substr(eq + 1);
    }
    return out;
}

TEST(MiddleburyExport, FilesReadBackWithOurReaderAndOpenCv) {
    const testing::ScratchDir dir;
    const fs::path scene = dir.write("scene.json", export_scene());
    const auto result = testing::run_depthsim("render '" + scene.string() + "' --out '" +
                                              (dir / "out").string() + "'");
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const fs::path mb = dir / "out/rig/middlebury/000000";
    const std::vector<std::pair<std::string, std::string>> views = {{"left", "0"}, {"right", "1"}};
    for (const auto& [view, n] : views) {
        const sim::Frame frame = sim::read_exr(dir / ("out/rig/" + view + "/000000.exr"));
        const auto disparity = frame.floats("disparity");
        const sim::ImageF ours = sim::read_pfm(mb / ("disp" + n + "GT.pfm"));
        const cv::Mat cv_pfm =
            cv::imread((mb / ("disp" + n + "GT.pfm")).string(), cv::IMREAD_UNCHANGED);
        ASSERT_EQ(ours.width, kW);
        ASSERT_EQ(ours.height, kH);
        ASSERT_EQ(cv_pfm.type(), CV_32FC1);
        ASSERT_EQ(cv_pfm.cols, kW);
        int unknown = 0;
        for (int y = 0; y < kH; ++y) {
            for (int x = 0; x < kW; ++x) {
                const float d = disparity[y * kW + x];
                const float a = ours.pixels[y * kW + x];
                const float b = cv_pfm.at<float>(y, x);
                if (std::isfinite(d)) {
                    EXPECT_EQ(a, d);
                    EXPECT_EQ(b, d);  // OpenCV flips the bottom-to-top rows as we do
                } else {
                    EXPECT_TRUE(std::isinf(a) && std::isinf(b));
                    ++unknown;
                }
            }
        }
        EXPECT_EQ(unknown, 0);  // the wall fills the view
        // im<n>.png: grey round(255 DN / adc_max).
        const cv::Mat im = cv::imread((mb / ("im" + n + ".png")).string(), cv::IMREAD_UNCHANGED);
        ASSERT_EQ(im.type(), CV_8UC1);
        const auto raw = frame.uints("raw");
        const double adc_max = frame.metadata()["adc_max_dn"].get<double>();
        for (int i = 0; i < kW * kH; ++i) {
            EXPECT_EQ(im.at<std::uint8_t>(i / kW, i % kW), std::lround(255.0 * raw[i] / adc_max));
        }
        // mask<n>nocc.png: 255 non-occluded, 128 occluded (no pixel lacks ground truth).
        const cv::Mat mask =
            cv::imread((mb / ("mask" + n + "nocc.png")).string(), cv::IMREAD_UNCHANGED);
        ASSERT_EQ(mask.type(), CV_8UC1);
        const auto nonocc = frame.floats("mask.nonocc");
        int occluded = 0;
        for (int i = 0; i < kW * kH; ++i) {
            const int m = mask.at<std::uint8_t>(i / kW, i % kW);
            EXPECT_EQ(m, nonocc[i] == 1.0f ? 255 : 128);
            occluded += m == 128;
        }
        EXPECT_GT(occluded, 10);
    }
    const auto calib = parse_calib(testing::read_file(mb / "calib.txt"));
    const std::string k =
        fmt::format("[{} 0 {}; 0 {} {}; 0 0 1]", kF, 0.5 * (kW - 1), kF, 0.5 * (kH - 1));
    EXPECT_EQ(calib.at("cam0"), k);
    EXPECT_EQ(calib.at("cam1"), k);
    EXPECT_EQ(std::stod(calib.at("doffs")), 0.0);
    EXPECT_EQ(std::stod(calib.at("baseline")), kBaseline * 1000.0);  // mm
    EXPECT_EQ(calib.at("width"), std::to_string(kW));
    EXPECT_EQ(calib.at("height"), std::to_string(kH));
    EXPECT_EQ(calib.at("isint"), "0");
    EXPECT_EQ(calib.at("dyavg"), "0");
    EXPECT_EQ(calib.at("dymax"), "0");
    // Wall at 3 m: d = 35 * 0.15 / 3 = 1.75; sphere front at 1.25 m: d = 4.2.
    EXPECT_EQ(calib.at("vmin"), "1");
    EXPECT_EQ(calib.at("vmax"), "5");
    EXPECT_EQ(calib.at("ndisp"), "6");
    EXPECT_EQ(calib.size(), 12u);
    // Z = baseline * f / (d + doffs) with calib's numbers gives the wall's depth back.
    const sim::ImageF disp0 = sim::read_pfm(mb / "disp0GT.pfm");
    EXPECT_NEAR(std::stod(calib.at("baseline")) * kF / disp0.pixels[0], 3000.0, 1e-3);  // mm
}

TEST(MiddleburyExport, ABadSceneWritesNothing) {
    const testing::ScratchDir dir;
    std::string text = export_scene();
    text.replace(text.find("\"middlebury\": true"), 18, "\"middlebury\": 1");
    const fs::path scene = dir.write("scene.json", text);
    const auto result = testing::run_depthsim("render '" + scene.string() + "' --out '" +
                                              (dir / "out").string() + "'");
    EXPECT_EQ(result.exit_code, 2);
    EXPECT_THAT(result.err, ::testing::HasSubstr("/sensors/0/middlebury:"));
    EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
    EXPECT_FALSE(fs::exists(dir / "out"));
}

// The shipped example renders and writes its Middlebury export, with all five objects
// (the three walls, the floor and the sphere) in the left view.
TEST(MiddleburyExport, ExampleStereoSceneRenders) {
    const testing::ScratchDir dir;
    const auto result = testing::run_depthsim(
        "render '" + testing::source_path("examples/stereo_textures.json").string() + "' --out '" +
        (dir / "out").string() + "'");
    ASSERT_EQ(result.exit_code, 0) << result.err;
    for (const char* f : {"im0.png", "im1.png", "disp0GT.pfm", "disp1GT.pfm", "mask0nocc.png",
                          "mask1nocc.png", "calib.txt"}) {
        EXPECT_TRUE(fs::exists(dir / "out/rig/middlebury/000000" / f)) << f;
    }
    const sim::Frame left = sim::read_exr(dir / "out/rig/left/000000.exr");
    const auto instance = left.uints("instance");
    const auto material = left.uints("material");
    int seen[6] = {};
    for (std::size_t i = 0; i < instance.size(); ++i) seen[std::min(5u, instance[i])] += 1;
    for (int id = 1; id <= 5; ++id) EXPECT_GT(seen[id], 50) << "instance " << id;
    EXPECT_EQ(material.size(), instance.size());
}

}  // namespace
}  // namespace depthsim::sensors
