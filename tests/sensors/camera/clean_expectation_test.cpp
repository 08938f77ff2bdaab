// Noise-free renders are clean: with `"noise": false` a camera's expected electrons on
// a smooth scene follow the smooth analytic law, because the pixel samples are
// low-discrepancy points rather than independent random ones (sim/sampler.h) and a
// pinhole's disc aperture is integrated exactly (sensors/camera/lens.h). The scene: a
// Lambertian plane at z = 2 m lit by a point light at the pinhole, seen by an
// undistorted f/2.8 camera. Irradiance on the plane falls as
// I cos(theta) / r^2 = I cos^3(theta) / z^2, and the lens gathers in proportion to the
// mean geometry factor of the aperture disc (cos^4(theta) / s'^2 for a small
// aperture; 1.6 % more at this field's corner for f/2.8). So the expected electrons
// are A cos^3(theta) G(theta), one scale A for the whole image.

#include "sensors/camera/lens.h"
#include "tests/support/scene_loading.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace depthsim::sensors {
namespace {

constexpr int kWidth = 64;
constexpr int kHeight = 48;
constexpr double kF = 55.0;  // px: a 60 deg field of view across 64 px

// The worst relative deviation of `electrons_mean` from A cos^3(theta) G, A fitted as
// the median ratio, over every pixel, for `sampler` ("" for the default).
double worst_deviation(const std::string& sampler, int spp) {
    const std::string sampler_key =
        sampler.empty() ? std::string() : R"(, "sampler": ")" + sampler + "\"";
    const std::string json = R"({"seed": 7,
  "objects": [{"shape": "plane", "size_m": [20, 20], "transform": {"translation_m": [0, 0, 2]},
               "material": {"model": "lambertian", "base_color": [0.8, 0.8, 0.8]}}],
  "lights": [{"type": "point", "position_m": [0, 0, 0], "power_w": 50}],
  "sensors": [{"name": "c", "type": "camera", "width": 64, "height": 48,
        "intrinsics": {"fx": 55, "fy": 55, "cx": 31.5, "cy": 23.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
        "exposure_s": 0.01, "ground_truth": false,
        "pixel": {"full_well_e": 1e12, "adc_bits": 32, "noise": false},
        "render": {"samples_per_pixel": )" +
                             std::to_string(spp) + sampler_key + "}}]}";
    const testing::LoadedScene loaded = testing::load_scene(json);
    FrameRequest request;
    request.seed = loaded.seed;
    const sim::Frame frame =
        std::move(loaded.sensors.front()->capture(*loaded.scene, request).front().frame);
    const auto electrons = frame.floats("electrons_mean");
    std::vector<double> ratio(electrons.size());
    for (int j = 0; j < kHeight; ++j) {
        for (int i = 0; i < kWidth; ++i) {
            const double x = (i - 31.5) / kF, y = (j - 23.5) / kF;
            const std::size_t k = static_cast<std::size_t>(j) * kWidth + i;
            const double cos3 = std::pow(1.0 + x * x + y * y, -1.5);
            // The aperture's mean geometry factor in units of the pixel pitch (any length
            // unit: only the ratios s : h : r matter), s' = f, r = f / (2 N).
            const double g = mean_disc_geometry(kF, std::hypot(i - 31.5, j - 23.5), kF / 5.6);
            ratio[k] = electrons[k] / (cos3 * g);
        }
    }
    std::vector<double> sorted = ratio;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double a = sorted[sorted.size() / 2];
    double worst = 0.0;
    for (double r : ratio) worst = std::max(worst, std::fabs(r / a - 1.0));
    std::printf("measured: %s sampler, %d spp: worst deviation from A cos^3 G %.4f %%\n",
                sampler.empty() ? "default" : sampler.c_str(), spp, 100.0 * worst);
    return worst;
}

TEST(CleanExpectation, InverseSquarePlaneFollowsItsLawWithin1PercentAt16Samples) {
    // The issue's bound. Measured: 0.02 % (0.05 % at 4 samples). What remains is the
    // footprint's curvature, which the law at the pixel centre leaves out.
    const double clean = worst_deviation("", 16);
    EXPECT_LT(clean, 0.01);
    // Independent points stray by 1.2 % at 16 samples (2.6 % at 4): the sampler, not
    // the law, makes the difference.
    EXPECT_GT(worst_deviation("independent", 16), 10.0 * clean);
    EXPECT_LT(worst_deviation("", 4), 0.01);
}

}  // namespace
}  // namespace depthsim::sensors
