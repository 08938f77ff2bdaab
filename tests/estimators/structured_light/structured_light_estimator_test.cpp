// The structured-light decoder on synthetic captures of a tilted, chequered plane seen
// through a distorted camera and a distorted, verged projector (tests/support/sl_synthetic.h):
// Gray-code columns, phase-shift sub-pixel coordinates, triangulated Z.

#include "estimators/structured_light/gray_decoder.h"
#include "estimators/structured_light/phase_decoder.h"
#include "estimators/structured_light/sl_calibration.h"
#include "estimators/structured_light/sl_capture.h"
#include "estimators/structured_light/sl_estimator.h"
#include "estimators/structured_light/sl_score.h"
#include "estimators/structured_light/triangulation.h"
#include "sim/error.h"
#include "tests/support/sl_synthetic.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>

namespace depthsim::estimators::structured_light {
namespace {

using ::testing::HasSubstr;

const nlohmann::json kGrayAndPhase = nlohmann::json::parse(
    R"([{"type": "gray_code"}, {"type": "phase_shift", "steps": 4, "periods_px": [16],
         "axes": "both"}])");

struct Decoded {
    SlScore score;
    sim::Frame frame;
};

Decoded decode_plane(const testing::SlRig& rig, const testing::SlNoise& noise,
                     const SlEstimatorOptions& options, bool noise_model = true) {
    const testing::SlSynthetic capture = testing::render_plane(rig, noise);
    const nlohmann::json sidecar =
        noise_model ? rig.sidecar(noise.gain_dn_per_e, noise.read_noise_e, noise.black_level_dn)
                    : rig.sidecar(0.0, 0.0, noise.black_level_dn);
    const SlCalibration cal = read_sl_calibration(sidecar, "rig.json");
    std::vector<std::span<const float>> planes(capture.planes.begin(), capture.planes.end());
    Decoded r{{}, estimate_structured_light(planes, cal, options)};
    r.score = score_structured_light(r.frame, {capture.proj_u, capture.z_m, capture.shadow});
    return r;
}

TEST(SlDecoder, NoiseFreeGrayColumnsEqualRoundedProjectorU) {
    const testing::SlRig rig;
    const Decoded r = decode_plane(rig, {}, {}, false);
    ASSERT_GT(r.score.lit_pixels, 20000u);  // most of the 240x180 image sees the pattern
    // Issue 5: >= 99.9% of lit pixels. Bilinear sampling flips a bit exactly at u = k + 0.5,
    // so the only misses are pixels within float rounding of a column boundary.
    EXPECT_GE(r.score.gray_column_accuracy, 0.999) << summary(r.score);
}

TEST(SlDecoder, NoiseFreeRowsToo) {
    testing::SlRig rig;
    const testing::SlSynthetic capture = testing::render_plane(rig, {});
    const SlCalibration cal = read_sl_calibration(rig.sidecar(0.0, 0.0, 64.0), "rig.json");
    std::vector<std::span<const float>> planes(capture.planes.begin(), capture.planes.end());
    const sim::Frame f = estimate_structured_light(planes, cal, {});
    const auto row = f.floats("proj.row");
    std::size_t lit = 0;
    std::size_t ok = 0;
    for (std::size_t p = 0; p < capture.shadow.size(); ++p) {
        if (capture.shadow[p] != 0.0f) continue;
        ++lit;
        ok += row[p] == std::round(capture.proj_v[p]);
    }
    EXPECT_GE(static_cast<double>(ok) / lit, 0.999);  // as for columns
}

TEST(SlDecoder, NoisyGrayColumnsAtNormalExposure) {
    const testing::SlRig rig;
    testing::SlNoise noise;
    noise.enabled = true;  // white ~ 6000 e- x albedo, shot + 5 e- read noise, 12 bits
    const Decoded r = decode_plane(rig, noise, {});
    // Issue 5: >= 99% under the pixel model's noise at a normal exposure. A pixel flips to the
    // neighbouring column when noise crosses the boundary: within ~sigma/(2 contrast) ~ 1% of
    // a projector px of it on the dark squares (0.5% on the bright ones), i.e. ~0.8% of pixels
    // (measured 99.2%).
    EXPECT_GE(r.score.gray_column_accuracy, 0.99) << summary(r.score);
    EXPECT_GE(r.score.valid_fraction, 0.999) << summary(r.score);  // contrast >> 5 sigma
    // Refusing ambiguous bits (|p - inv| < 1 sigma) trades ~2% coverage for fewer flips.
    SlEstimatorOptions strict;
    strict.gray.bit_sigmas = 1.0;
    const Decoded s = decode_plane(rig, noise, strict);
    EXPECT_LT(s.score.valid_fraction, r.score.valid_fraction - 0.01) << summary(s.score);
    const double wrong_valid = 1.0 - s.score.gray_column_accuracy / s.score.valid_fraction;
    EXPECT_LT(wrong_valid, 1.0 - r.score.gray_column_accuracy) << summary(s.score);
}

TEST(SlDecoder, WithoutInversesThresholdsAgainstWhiteAndBlack) {
    testing::SlRig rig;
    rig.patterns = nlohmann::json::parse(R"([{"type": "gray_code", "inverted": false}])");
    const Decoded r = decode_plane(rig, {}, {}, false);
    // Noise-free: pattern vs (white + black) / 2 flips exactly where pattern vs inverse does.
    EXPECT_GE(r.score.gray_column_accuracy, 0.999) << summary(r.score);
    rig.patterns = nlohmann::json::parse(
        R"([{"type": "gray_code", "inverted": false, "white_black": false}])");
    EXPECT_THROW(decode_plane(rig, {}, {}, false), sim::Error);
}

TEST(SlDecoder, TwoPeriodsUnwrapLongestFirst) {
    testing::SlRig rig;
    rig.patterns = nlohmann::json::parse(
        R"([{"type": "gray_code"}, {"type": "phase_shift", "steps": 5, "periods_px": [9, 37]}])");
    const Decoded r = decode_plane(rig, {}, {}, false);
    // As the single-period case; the 9 px fringes are sampled more coarsely (bilinear
    // distortion ~(2 pi / 9)^2 / 8 = 6%), so allow 0.05 px.
    EXPECT_GE(r.score.column_accuracy, 0.999) << summary(r.score);
    EXPECT_LT(r.score.u_rms_px, 0.05) << summary(r.score);
    EXPECT_EQ(r.frame.metadata()["estimator"]["phase_columns"], true);
}

TEST(SlDecoder, ShadowAndOutsideAreRefusedNotGuessed) {
    testing::SlRig rig;
    rig.verge_deg = 0.0;  // the projector misses the left part of the image
    const Decoded r = decode_plane(rig, {}, {}, false);
    const auto valid = r.frame.uints("valid");
    const auto reason = r.frame.uints("decode.reason");
    const testing::SlSynthetic capture = testing::render_plane(rig, {});
    std::size_t shadow = 0;
    for (std::size_t p = 0; p < valid.size(); ++p) {
        if (capture.shadow[p] == 0.0f) continue;
        ++shadow;
        // Unlit pixels see only ambient light: white == black, below any contrast threshold.
        EXPECT_EQ(valid[p], 0u);
        EXPECT_EQ(reason[p], static_cast<std::uint32_t>(DecodeReason::kLowContrast));
    }
    EXPECT_GT(shadow, 1000u);
}

TEST(SlDecoder, PhaseShiftGivesSubPixelCoordinatesAndZWithinATenthOfAPercent) {
    testing::SlRig rig;
    rig.patterns = kGrayAndPhase;
    const Decoded r = decode_plane(rig, {}, {}, false);
    EXPECT_GE(r.score.column_accuracy, 0.999) << summary(r.score);
    // Bilinear sampling of a 16 px cosine distorts it by ~(2 pi / 16)^2 / 8 = 2% between
    // samples, which moves the least-squares phase by at most ~0.02 px (measured ~0.01).
    EXPECT_LT(r.score.u_rms_px, 0.02) << summary(r.score);
    // Issue 5: Z within 0.1% on a plane. 0.02 px of ~48 px disparity is 0.04%.
    EXPECT_LT(r.score.z_max_rel, 1e-3) << summary(r.score);
    EXPECT_GE(r.score.valid_fraction, 0.999) << summary(r.score);
}

TEST(SlDecoder, ColumnsOnlyTriangulationThroughDistortionMatchesRayRay) {
    testing::SlRig rig;
    rig.patterns = kGrayAndPhase;
    SlEstimatorOptions columns_only;
    columns_only.use_rows = false;
    const Decoded sheet = decode_plane(rig, {}, columns_only, false);
    // The ray-sheet solution uses u only; same 0.1% bound as ray-ray.
    EXPECT_LT(sheet.score.z_max_rel, 1e-3) << summary(sheet.score);
    EXPECT_EQ(sheet.frame.metadata()["estimator"]["triangulation"], "ray-sheet (columns)");
    EXPECT_TRUE(std::isnan(sheet.frame.floats("proj.v")[sheet.frame.pixel_count() / 2]));
}

TEST(SlDecoder, NoisyPhaseZOnAPlane) {
    testing::SlRig rig;
    rig.patterns = kGrayAndPhase;
    testing::SlNoise noise;
    noise.enabled = true;
    const Decoded r = decode_plane(rig, noise, {});
    // Phase noise: sigma_u = p / (2 pi) * sigma_I sqrt(2 / N) / B ~ 16 / 6.28 * 30 * 0.7 / 1000
    // ~ 0.05 px, i.e. 0.1% of the 48 px disparity at one sigma: the median stays well below.
    EXPECT_LT(r.score.z_median_rel, 1e-3) << summary(r.score);
    EXPECT_LT(r.score.u_rms_px, 0.1) << summary(r.score);  // twice the estimate above
    // The Gray code decides the column; the noisy phase only refines it (rounding a noisy
    // phase near a column boundary is no column decision).
    EXPECT_GE(r.score.gray_column_accuracy, 0.99) << summary(r.score);
}

TEST(SlDecoder, ResultDoesNotDependOnThreadCount) {
    testing::SlRig rig;
    rig.patterns = kGrayAndPhase;
    testing::SlNoise noise;
    noise.enabled = true;
    sim::Frame one;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = decode_plane(rig, noise, {}).frame;
    }
    const sim::Frame many = decode_plane(rig, noise, {}).frame;
    for (const char* name : {"Z", "proj.u", "proj.v"}) {
        const auto a = one.floats(name);
        const auto b = many.floats(name);
        ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size_bytes()), 0) << name;
    }
}

TEST(PhaseUnwrap, GrayIndexOffByOneAtPeriodBoundaryStillUnwraps) {
    // One pixel, 4 steps, period 16, true x = 15.8 (just before a period boundary): the
    // Gray index says 17 (off by one beyond the boundary); rounding the difference picks 15.8.
    constexpr double kX = 15.8;
    std::vector<std::vector<float>> images(4, std::vector<float>(1));
    for (int n = 0; n < 4; ++n) {
        images[n][0] =
            static_cast<float>(100 + 50 * std::cos(2 * sim::kPi * kX / 16 - 2 * sim::kPi * n / 4));
    }
    std::vector<std::span<const float>> planes(images.begin(), images.end());
    PhaseAxisLayout layout{{PhasePeriod{16.0, {0, 1, 2, 3}}}};
    for (std::int32_t gray : {15, 16, 17}) {
        std::vector<std::int32_t> index{gray};
        std::vector<DecodeReason> reason{DecodeReason::kValid};
        PhaseDecodeOptions options;
        options.max_gray_mismatch_px = 1.5;
        const std::vector<float> x = decode_phase(planes, 1, 1, layout, index, {}, options, reason);
        EXPECT_NEAR(x[0], kX, 1e-4) << gray;  // float samples: ~1e-5 px
    }
}

TEST(Triangulation, RayRayAndRaySheetRecoverAKnownPoint) {
    const testing::SlRig rig;
    const SlCalibration cal = read_sl_calibration(rig.sidecar(), "rig.json");
    const Triangulator t(cal);
    const sim::Vec3d point(0.13, -0.07, 1.3);
    const sim::Affine3d projector_from_camera = cal.camera_from_projector.inverse();
    const sim::Vec2d uv = *cal.projector.project(projector_from_camera * point);
    const sim::Vec3d ray = point.normalized();
    const auto a = t.from_pixel(ray, uv.x(), uv.y());
    const auto b = t.from_column(ray, uv.x());
    ASSERT_TRUE(a && b);
    // Exact geometry: errors are the inverse distortion's 1e-9 px convergence.
    EXPECT_LT((a->point_cam - point).norm(), 1e-7);
    EXPECT_LT(a->gap_m, 1e-7);
    // The sheet is fitted through rays 1 px apart; its curvature under k1 = 0.04 is ~1e-6.
    EXPECT_LT((b->point_cam - point).norm(), 1e-5);
}

TEST(SlCalibration, MissingAndBadKeysNameTheirPath) {
    const testing::SlRig rig;
    const auto error = [](nlohmann::json doc) {
        try {
            read_sl_calibration(doc, "calib.json");
        } catch (const sim::ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("no ConfigError");
    };
    nlohmann::json doc = rig.sidecar();
    doc["projector"].erase("intrinsics");
    EXPECT_THAT(error(doc), HasSubstr("calib.json: /projector/intrinsics: is required"));
    doc = rig.sidecar();
    doc.erase("patterns");
    EXPECT_THAT(error(doc), HasSubstr("calib.json: /patterns: is required"));
    doc = rig.sidecar();
    doc["projector"]["camera_from_projector"][0][0] = 2.0;
    EXPECT_THAT(error(doc),
                HasSubstr("/projector/camera_from_projector: must be a rigid transform"));
    doc = rig.sidecar();
    doc["width"] = 0;
    EXPECT_THAT(error(doc), HasSubstr("calib.json: /width: must be an integer in [1, 32768]"));
    doc = rig.sidecar();
    doc["sensor"]["pixel"]["gain_dn_per_e"] = -1;
    EXPECT_THAT(error(doc), HasSubstr("/sensor/pixel/gain_dn_per_e: must be >= 0"));
}

TEST(SlDecoder, RefusesAStackWithoutGrayColumnsOrTheWrongImageCount) {
    testing::SlRig rig;
    rig.patterns = nlohmann::json::parse(R"([{"type": "gray_code", "axes": "rows"}])");
    const SlCalibration cal = read_sl_calibration(rig.sidecar(), "rig.json");
    std::vector<std::vector<float>> images(cal.patterns.size(), std::vector<float>(240 * 180));
    std::vector<std::span<const float>> planes(images.begin(), images.end());
    EXPECT_THROW(estimate_structured_light(planes, cal, {}), sim::Error);
    planes.pop_back();
    EXPECT_THROW(estimate_structured_light(planes, cal, {}), sim::Error);
}

}  // namespace
}  // namespace depthsim::estimators::structured_light
