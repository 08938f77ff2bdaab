#pragma once
// Stereo pairs rendered by the stereo rig (tests/support/stereo_test_scene.h) for the matcher's
// end-to-end tests: 8-bit grey images from the raw DN, the rig's exact left-view disparity
// and its mask.nonocc, and OpenCV's StereoSGBM on the same images.

#include "estimators/stereo/cost_volume.h"
#include "tests/support/stereo_test_scene.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace depthsim::testing::rendered_stereo {

namespace st = estimators::stereo;
namespace rig = sensors::stereo_test;

inline constexpr int kW = 200;
inline constexpr int kH = 150;
inline constexpr double kF = 180.0;
inline constexpr double kBaseline = 0.1;
inline constexpr int kMaxDisparity = 48;

struct RenderedPair {
    st::GreyImage left, right;  // 8-bit grey levels from raw DN (as the Middlebury export)
    std::vector<float> truth, nonocc;
};

inline st::GreyImage grey8(const sim::Frame& frame) {
    const double max_dn = frame.metadata().at("adc_max_dn").get<double>();
    st::GreyImage g{frame.width(), frame.height(), std::vector<float>(frame.pixel_count())};
    const auto raw = frame.uints("raw");
    for (std::size_t i = 0; i < raw.size(); ++i) {
        g.pixels[i] = std::round(std::min(255.0, 255.0 * raw[i] / max_dn));
    }
    return g;
}

/// A noise-free rig (expected DN) with the default lens (vignetting on: a surface point is
/// brighter in one view than in the other by the cos^4 falloff at its two image positions,
/// up to ~3% here) of `objects` lit by a uniform environment, `samples` per pixel.
/// `lens`: extra keys for the rig block (e.g. a "lens" block), empty for the default camera.
inline RenderedPair render(const std::string& objects, int samples, const std::string& lens = "") {
    const std::string extra = fmt::format(
        R"("pixel": {{"noise": false, "full_well_e": 20000, "gain_dn_per_e": 0.2}},
           "exposure_s": 0.01,{}
           "render": {{"samples_per_pixel": {}, "max_bounces": 1, "pixel_filter": "point"}})",
        lens.empty() ? "" : " " + lens + ",", samples);
    const rig::Loaded l =
        rig::load(rig::scene_json(objects, rig::rig_block(kW, kH, kF, kBaseline, extra),
                                  R"({"type": "ambient", "radiance_w_m2_sr": 0.4})"));
    const std::vector<sensors::SensorFrame> views = rig::capture(l);
    RenderedPair p;
    for (const sensors::SensorFrame& v : views) {
        if (v.view == "left") {
            p.left = grey8(v.frame);
            const auto d = v.frame.floats("disparity");
            const auto m = v.frame.floats("mask.nonocc");
            p.truth.assign(d.begin(), d.end());
            p.nonocc.assign(m.begin(), m.end());
        } else if (v.view == "right") {
            p.right = grey8(v.frame);
        }
    }
    EXPECT_EQ(p.left.pixels.size(), p.right.pixels.size());
    // Neither matcher can see the partners of the left kMaxDisparity columns (SGBM leaves
    // them empty): score both where both can match.
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kMaxDisparity; ++x)
            p.nonocc[static_cast<std::size_t>(y) * kW + x] = 0.0f;
    }
    return p;
}

/// A value-noise textured grey Lambertian material (contrast 0.1 .. 0.9).
inline const char* kNoise =
    R"({"model": "lambertian", "texture": {"type": "value_noise", "space": "world", "scale": 0.06,
        "octaves": 3, "seed": 7, "color0": [0.1, 0.1, 0.1], "color1": [0.9, 0.9, 0.9]}})";

/// OpenCV's StereoSGBM settings.
struct SgbmConfig {
    int block = 5;
    int uniqueness_ratio = 10;
    int speckle_window = 100;
    int speckle_range = 32;
    int disp12_max_diff = 1;
    int mode = cv::StereoSGBM::MODE_SGBM_3WAY;
};

/// OpenCV's StereoSGBM on the pair (grey, cn = 1: P1 = 8 bs^2, P2 = 32 bs^2, preFilterCap
/// 63, as OpenCV's samples/cpp/stereo_match.cpp); px, +inf where it gives no disparity.
inline std::vector<float> sgbm(const RenderedPair& p, const SgbmConfig& c) {
    const auto to_mat = [](const st::GreyImage& g) {
        cv::Mat m(g.height, g.width, CV_8UC1);
        for (int y = 0; y < g.height; ++y) {
            for (int x = 0; x < g.width; ++x)
                m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(g.at(x, y));
        }
        return m;
    };
    auto matcher = cv::StereoSGBM::create(
        0, kMaxDisparity, c.block, 8 * c.block * c.block, 32 * c.block * c.block, c.disp12_max_diff,
        63, c.uniqueness_ratio, c.speckle_window, c.speckle_range, c.mode);
    cv::Mat disp;
    matcher->compute(to_mat(p.left), to_mat(p.right), disp);
    std::vector<float> out(p.truth.size());
    for (int y = 0; y < disp.rows; ++y) {
        for (int x = 0; x < disp.cols; ++x) {
            const short v = disp.at<short>(y, x);
            out[static_cast<std::size_t>(y) * disp.cols + x] =
                v < 0 ? std::numeric_limits<float>::infinity() : v / 16.0f;  // 4 fraction bits
        }
    }
    return out;
}

/// A textured wall at 2 m and a textured sphere at 0.9 m in front of it.
inline std::string sphere_and_wall() {
    return rig::plane_at(2.0, 20.0, 0.0, kNoise) + "," +
           R"({"shape": "sphere", "radius_m": 0.25, "transform": {"translation_m": [0.05, 0.0, 0.9]},
               "material": )" +
           std::string(kNoise) + "}";
}

/// A textured wall at 2 m with two textured boxes in front: one turned 35 degrees about the
/// vertical (two slanted faces) at 1.1 m, one upright at 1.5 m.
inline std::string boxes_and_wall() {
    return rig::plane_at(2.0, 20.0, 0.0, kNoise) + "," +
           R"({"shape": "box", "size_m": [0.3, 0.35, 0.3],
               "transform": {"translation_m": [-0.05, 0.05, 1.1], "rotation_deg": [0, 35, 0]},
               "material": )" +
           std::string(kNoise) + "}," +
           R"({"shape": "box", "size_m": [0.2, 0.4, 0.2],
               "transform": {"translation_m": [0.35, -0.05, 1.5]}, "material": )" +
           std::string(kNoise) + "}";
}

}  // namespace depthsim::testing::rendered_stereo
