// Active stereo: a stereo rig carrying a dot projector (RealSense D4xx style). On a
// textureless wall the passive pair has nothing to match; the projected dots, seen by
// both views, give SGM the texture it needs, and the disparity then matches the rig's
// exact ground truth.

#include "estimators/stereo/disparity_error.h"
#include "estimators/stereo/stereo_matcher.h"
#include "sim/error.h"
#include "tests/support/stereo_test_scene.h"

#include <gtest/gtest.h>

#include <cmath>

namespace depthsim::sensors {
namespace {

namespace st = estimators::stereo;
using namespace stereo_test;

constexpr int kW = 160;
constexpr int kH = 120;
constexpr int kMaxDisparity = 32;

const char* kDots = R"("projector": {"width": 160, "height": 120, "intrinsics": {"hfov_deg": 70},
        "baseline_m": 0.05, "power_w": 0.3},
    "patterns": [{"type": "dots", "density": 0.1, "radius_px": 1.0, "seed": 4}])";

std::string rig(const std::string& projector) {
    return rig_block(kW, kH, 120.0, 0.08,
                     std::string(R"("pixel": {"noise": false, "full_well_e": 20000},
                        "lens": {"vignetting": false}, "exposure_s": 0.01,
                        "render": {"samples_per_pixel": 4, "max_bounces": 1})") +
                         (projector.empty() ? "" : ", " + projector));
}

// Grey levels 0..255 from raw DN.
st::GreyImage grey(const sim::Frame& f) {
    const double max_dn = f.metadata().at("adc_max_dn").get<double>();
    st::GreyImage g{f.width(), f.height(), std::vector<float>(f.pixel_count())};
    const auto raw = f.uints("raw");
    for (std::size_t i = 0; i < raw.size(); ++i) g.pixels[i] = std::round(255.0 * raw[i] / max_dn);
    return g;
}

st::DisparityErrorStats match(const std::string& projector) {
    // A plain grey wall at 1.1 m under dim ambient light.
    const Loaded l = load(scene_json(plane_at(1.1, 20.0), rig(projector),
                                     R"({"type": "ambient", "radiance_w_m2_sr": 0.2})"));
    const std::vector<SensorFrame> views = capture(l);
    st::StereoOptions o;
    o.max_disparity = kMaxDisparity;
    const st::StereoResult r =
        st::match_stereo(grey(views[0].frame), grey(views[1].frame), st::resolve(o));
    std::vector<float> mask(views[0].frame.pixel_count(), 0.0f);
    const auto nonocc = views[0].frame.floats("mask.nonocc");
    for (int y = 0; y < kH; ++y) {
        for (int x = kMaxDisparity; x < kW; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * kW + x;
            mask[i] = nonocc[i];
        }
    }
    return st::score_disparity(r.disparity, views[0].frame.floats("disparity"), mask);
}

TEST(ActiveStereo, DotsMakeATexturelessWallMatchable) {
    const st::DisparityErrorStats passive = match("");
    const st::DisparityErrorStats active = match(kDots);
    // Passive: a uniform wall leaves only the images' sampling noise to match; most
    // pixels are refused or wrong. Active: the dots (10% of the projector's pixels, about
    // two camera pixels across) texture the wall in both views. Measured: bad-1.0 6.6%,
    // nearly all of it the 5% the left-right check refuses where dots are sparse, and a
    // mean error of 0.22 px over the matched pixels.
    EXPECT_GT(passive.bad_1, 0.5) << st::summary(passive);
    EXPECT_LT(active.bad_1, 0.1) << st::summary(active);
    EXPECT_LT(active.average_error_px, 0.3) << st::summary(active);
}

TEST(ActiveStereo, SidecarRecordsTheProjectorAndItsPattern) {
    const Loaded l = load(scene_json(plane_at(1.1, 20.0), rig(kDots)));
    const std::vector<SensorFrame> views = capture(l);
    for (const SensorFrame& v : views) {
        const nlohmann::json& meta = v.frame.metadata();
        ASSERT_TRUE(meta.contains("projector")) << v.view;
        EXPECT_EQ(meta["projector"]["width"], 160);
        EXPECT_EQ(meta["patterns"]["names"], nlohmann::json::array({"dots"}));
    }
}

TEST(ActiveStereo, RefusesAProjectorWithoutOneSinglePattern) {
    const auto error = [](const std::string& extra) {
        try {
            load(scene_json(plane_at(1.1), rig(extra)));
        } catch (const sim::ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_NE(error(R"("projector": {"width": 32, "height": 24, "intrinsics": {"hfov_deg": 60}})")
                  .find("/sensors/0/patterns: is required with a projector"),
              std::string::npos);
    EXPECT_NE(error(R"("projector": {"width": 32, "height": 24, "intrinsics": {"hfov_deg": 60}},
                       "patterns": [{"type": "gray_code"}])")
                  .find("/sensors/0/patterns: a stereo rig's projector shows exactly one pattern"),
              std::string::npos);
    EXPECT_NE(error(R"("patterns": [{"type": "dots"}])").find("/sensors/0/patterns: only with"),
              std::string::npos);
}

}  // namespace
}  // namespace depthsim::sensors
