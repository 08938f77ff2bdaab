// A rendered textured plane shows its procedural texture at the analytic image
// positions: a camera looks straight at a Lambertian plane lit head-on by a
// directional light, so each pixel's radiance is rho(x) E / pi with rho the texture's
// colour at the point the pixel centre's ray hits, worked out here from the pinhole
// geometry and each texture space's coordinates.

#include "sim/procedural_texture.h"
#include "tests/support/stereo_test_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace depthsim::sensors {
namespace {

using sim::Vec3d;
using namespace stereo_test;

constexpr int kW = 64, kH = 48;
constexpr double kF = 40.0;
constexpr double kDepth = 2.0;
constexpr double kSize = 4.0;  // the plane's side (m): fills the view
constexpr double kIrradiance = 3.0;
constexpr double kLo = 0.1, kHi = 0.9;

// The pattern value t at world point p on the plane (object frame = world - (0, 0, 2)).
using Pattern = std::function<double(const Vec3d& world, double u, double v)>;

void expect_texture(const std::string& texture, const Pattern& pattern) {
    const std::string scene = fmt::format(R"({{"objects": [{{"shape": "plane", "size_m": [{}, {}],
        "transform": {{"translation_m": [0, 0, {}]}},
        "material": {{"model": "lambertian", "texture": {}}}}}],
        "lights": [{{"type": "directional", "direction": [0, 0, 1], "irradiance_w_m2": {}}}],
        "sensors": [{{"name": "cam", "type": "camera", "width": {}, "height": {},
          "intrinsics": {{"fx": {}, "fy": {}, "cx": {}, "cy": {}}},
          "pose": {{"world_from_camera": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}},
          "render": {{"samples_per_pixel": 1, "max_bounces": 1, "pixel_filter": "point"}}}}]}})",
                                          kSize, kSize, kDepth, texture, kIrradiance, kW, kH, kF,
                                          kF, 0.5 * (kW - 1), 0.5 * (kH - 1));
    const Loaded l = load(scene);
    const sim::Frame frame = std::move(capture(l).front().frame);
    const auto r = frame.floats("R");
    int lo = 0, hi = 0;
    for (int j = 0; j < kH; ++j) {
        for (int i = 0; i < kW; ++i) {
            const Vec3d p(kDepth * (i - 0.5 * (kW - 1)) / kF, kDepth * (j - 0.5 * (kH - 1)) / kF,
                          kDepth);
            // make_plane's uv: u = x / size + 1/2, v = 1/2 - y / size (object frame).
            const double u = p.x() / kSize + 0.5, v = 0.5 - p.y() / kSize;
            const double t = pattern(p, u, v);
            const double expected = ((1.0 - t) * kLo + t * kHi) * kIrradiance / sim::kPi;
            // Float radiance of one deterministic light sample: 1e-5 relative covers
            // float rounding; a texture sampled at the wrong place is off by 800%.
            EXPECT_NEAR(r[j * kW + i], expected, 1e-5 * expected)
                << texture << " at " << i << "," << j;
            (t < 0.5 ? lo : hi) += 1;
        }
    }
    EXPECT_GT(lo, 100) << texture;
    EXPECT_GT(hi, 100) << texture;
}

// Pixel centres sit at multiples of kDepth / kF = 0.05 m off the centre plus 0.025 m,
// never on the edges below (multiples of 0.3 m or 0.1 uv = 0.4 m), so no pixel is ambiguous.
TEST(TexturedPlane, CheckerInUvSpaceAppearsAtItsAnalyticCells) {
    expect_texture(
        R"({"type": "checker", "period": 0.1, "color0": [0.1, 0.1, 0.1], "color1": [0.9, 0.9, 0.9]})",
        [](const Vec3d&, double u, double v) {
            const double cells = std::floor(u / 0.1) + std::floor(v / 0.1);
            return std::fabs(std::fmod(cells, 2.0));
        });
}

TEST(TexturedPlane, StripesInWorldSpaceAppearAtTheirAnalyticColumns) {
    expect_texture(R"({"type": "stripes", "space": "world", "axis": "x", "period": 0.3, "duty": 0.4,
        "color0": [0.1, 0.1, 0.1], "color1": [0.9, 0.9, 0.9]})",
                   [](const Vec3d& p, double, double) {
                       const double x = p.x() / 0.3;
                       return x - std::floor(x) < 0.4 ? 1.0 : 0.0;
                   });
}

TEST(TexturedPlane, ValueNoiseInObjectSpaceIsEvaluatedAtTheObjectPoint) {
    expect_texture(R"({"type": "value_noise", "space": "object", "scale": 0.4, "octaves": 2,
        "seed": 4, "color0": [0.1, 0.1, 0.1], "color1": [0.9, 0.9, 0.9]})",
                   [](const Vec3d& p, double, double) {
                       return sim::value_noise(p - Vec3d(0, 0, kDepth), 0.4, 2, 0.5, 4);
                   });
}

}  // namespace
}  // namespace depthsim::sensors
