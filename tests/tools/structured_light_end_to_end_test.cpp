// Structured light end to end, as a user runs it: `depthsim render` a structured_light
// sensor looking at a slanted wall, then `depthsim estimate structured-light` on the
// frame, and read the score it stores against the frame's ground truth.

#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <memory>
#include <string>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// Three scanners of the same wall (slanted 20 degrees, about 1 m away) under dim room light.
// gray_clean / gray_noisy: Gray code of the columns (inverses, white/black) from a 64-column
// projector, whose pixels each cover about 3 camera pixels, so the camera resolves every
// column; one sample through each pixel centre, so the only noise is the pixel model's
// (none, or shot + 5 e- read noise with white near 40% of full well). phase: Gray code
// plus 4-step phase shifting (16 px period) from a 256 x 192 projector on a 0.3 m
// baseline whose optics blur each pixel by a Gaussian of sigma 0.6 px (a real
// projection lens spreads a pixel over one to two pixels), seen by a 160 x 120 camera
// (hfov 20 degrees, f = 454 px, about 1.4 camera pixels per projector pixel on the
// wall) integrating its box-filtered pixels with 64 samples each.
// Three independent scanners at one pose: their projectors are not seen by the others
// ("seen_by_other_sensors": false), as if each scanned alone.
const char* kScene = R"({"seed": 3,
 "objects": [{"shape": "plane", "size_m": [6, 6], "transform": {"translation_m": [0, 0, 1.0], "rotation_deg": [0, 20, 0]},
   "material": {"model": "lambertian", "base_color": [0.7, 0.7, 0.7]}}],
 "lights": [{"type": "ambient", "radiance_w_m2_sr": 0.01}],
 "sensors": [
  {"name": "gray_clean", "type": "structured_light", "width": 160, "height": 120, "intrinsics": {"hfov_deg": 50},
   "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}, "exposure_s": 0.01,
   "pixel": {"noise": false, "full_well_e": 20000, "gain_dn_per_e": 0.2},
   "projector": {"width": 64, "height": 48, "intrinsics": {"hfov_deg": 60}, "baseline_m": 0.1, "rotation_deg": [0, -3, 0], "power_w": 0.5,
                 "seen_by_other_sensors": false},
   "patterns": [{"type": "gray_code", "axes": "columns"}],
   "render": {"samples_per_pixel": 1, "max_bounces": 1, "pixel_filter": "point"}},
  {"name": "gray_noisy", "type": "structured_light", "width": 160, "height": 120, "intrinsics": {"hfov_deg": 50},
   "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}, "exposure_s": 0.01,
   "pixel": {"read_noise_e": 5, "full_well_e": 20000, "gain_dn_per_e": 0.2},
   "projector": {"width": 64, "height": 48, "intrinsics": {"hfov_deg": 60}, "baseline_m": 0.1, "rotation_deg": [0, -3, 0], "power_w": 0.5,
                 "seen_by_other_sensors": false},
   "patterns": [{"type": "gray_code", "axes": "columns"}],
   "render": {"samples_per_pixel": 1, "max_bounces": 1, "pixel_filter": "point"}},
  {"name": "phase", "type": "structured_light", "width": 160, "height": 120, "intrinsics": {"hfov_deg": 20},
   "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}, "exposure_s": 0.01,
   "pixel": {"noise": false, "full_well_e": 20000, "gain_dn_per_e": 0.2},
   "projector": {"width": 256, "height": 192, "intrinsics": {"hfov_deg": 44}, "baseline_m": 0.3, "rotation_deg": [0, -8, 0], "power_w": 0.5,
                 "seen_by_other_sensors": false,
                 "psf": {"type": "gaussian", "sigma_px": 0.6}},
   "patterns": [{"type": "gray_code", "axes": "columns"}, {"type": "phase_shift", "steps": 4, "periods_px": [16]}],
   "render": {"samples_per_pixel": 64, "max_bounces": 1}}]})";

class StructuredLightEndToEnd : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        s_dir = std::make_unique<ScratchDir>();
        const CommandResult r = render_into(*s_dir, kScene);
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    static void TearDownTestSuite() { s_dir.reset(); }

    // The score `estimate structured-light` stores for sensor `name`'s frame 0.
    static json score(const std::string& name) {
        const fs::path input = s_dir->path() / "out" / name / "000000.exr";
        const fs::path out = s_dir->path() / (name + "_estimate.exr");
        const CommandResult r = run_depthsim("estimate structured-light --input '" +
                                             input.string() + "' --out '" + out.string() + "'");
        EXPECT_EQ(r.exit_code, 0) << r.err;
        const json sidecar = json::parse(read_file(s_dir->path() / (name + "_estimate.json")));
        EXPECT_TRUE(sidecar.contains("error_vs_ground_truth"));
        return sidecar.value("error_vs_ground_truth", json::object());
    }
    static std::unique_ptr<ScratchDir> s_dir;
};

std::unique_ptr<ScratchDir> StructuredLightEndToEnd::s_dir;

TEST_F(StructuredLightEndToEnd, NoiseFreeGrayColumns) {
    const json s = score("gray_clean");
    ASSERT_TRUE(s.contains("gray_column_accuracy")) << s.dump(1);
    // Most of the image is lit (the projector's 60-degree field covers the camera's 50).
    EXPECT_GT(s["lit_pixels"].get<double>(), 0.8 * 160 * 120) << s.dump(1);
    // The issue's criterion: the decoded column equals round(proj.u) on >= 99.9% of lit,
    // unshadowed pixels. Without noise only a column edge passing within float rounding
    // of a pixel's sight line could flip a bit (measured: 100%).
    EXPECT_GE(s["gray_column_accuracy"].get<double>(), 0.999) << s.dump(1);
}

TEST_F(StructuredLightEndToEnd, GrayColumnsWithPixelNoise) {
    const json s = score("gray_noisy");
    ASSERT_TRUE(s.contains("gray_column_accuracy")) << s.dump(1);
    // The issue's criterion with the pixel model's noise at a normal exposure: >= 99%. A
    // bit flips only where pattern and inverse are within a few noise sigmas, which
    // with sampling at the pixel centre means a column edge within a tiny fraction of a
    // pixel of it (measured: 100%).
    EXPECT_GE(s["gray_column_accuracy"].get<double>(), 0.99) << s.dump(1);
}

TEST_F(StructuredLightEndToEnd, PhaseShiftDepthOnAPlane) {
    const json s = score("phase");
    ASSERT_TRUE(s.contains("z_median_abs_rel")) << s.dump(1);
    EXPECT_GT(s["valid_fraction"].get<double>(), 0.99) << s.dump(1);
    // The issue's criterion: triangulated Z within 0.1% of the truth on a plane, asserted
    // for 99% of valid pixels. Measured: median 0.020%, 99th percentile 0.076%, proj.u
    // rms 0.026 px. Error budget: one projector pixel is ~1 cm of depth here (Z / (fx_p
    // b) = 1 / (317 x 0.3) ~ 1%), so 0.1% needs ~0.1 projector px. The blur removes the pixel
    // staircase (box pixels, pixel-centre sampling: the decoded coordinate is the pixel index, rms
    // 0.29 px, median 0.28%); with 0.6 px its aliases at 1 -+ 1/16 cycles/px keep < 2e-4 of the
    // fringe amplitude (tests/sensors/structured_light/projector_test.cpp), a phase error < 1e-3
    // px. What is left is the Monte Carlo noise of the camera's box filter: each of the 64 samples
    // is uniform over a pixel (0.29 camera px rms), so the pixel's mean sight line jitters
    // by 0.29 / 8 = 0.036 camera px rms, 0.036 / 137 px of disparity = 2.6e-4 of Z rms,
    // 99th percentile ~2.6 x that = 6.8e-4 (as measured, 7.6e-4): the asserted 1e-3
    // leaves a margin of 1.3x; the median of |N(0, 2.6e-4)| is 1.8e-4 (asserted < 4e-4).
    // (A thin-lens defocus blurs as well, but each sample then picks one box pixel through
    // one aperture point: at 16 samples that noise gave proj.u rms 0.11 px, 99th
    // percentile 0.33%; it falls as 1 / sqrt(samples), 0.03 px at 256.)
    EXPECT_LT(s["z_median_abs_rel"].get<double>(), 4e-4) << s.dump(1);
    EXPECT_LT(s["z_p99_abs_rel"].get<double>(), 1e-3) << s.dump(1);
}

}  // namespace
}  // namespace depthsim::testing
