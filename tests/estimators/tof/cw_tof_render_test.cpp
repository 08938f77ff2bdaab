// The CW-ToF estimator on frames rendered by the real tof_cw sensor (scene loaded from a
// JSON string through scenes/scene_file.h): a plane at a known distance decodes to the
// ground-truth range for 2-, 3- and 4-tap pixels, wrap-around at 80 MHz and its
// unwrapping with three frequencies, an offset emitter, and the decoded range's noise
// against the closed-form shot/read-noise prediction at four signal levels.

#include "estimators/tof/cw_tof_estimator.h"
#include "estimators/tof/tof_frame.h"
#include "scenes/scene_file.h"
#include "sensors/registry.h"
#include "sim/scene.h"
#include "tests/support/test_support.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

namespace depthsim::estimators::tof {
namespace {

constexpr double kC = 299792458.0;
constexpr int kW = 32;
constexpr int kH = 24;

// A Lambertian plane (NIR reflectance 0.8) placed by `plane_transform`, seen by one tof_cw
// sensor at the origin looking down +z with the extra keys `sensor_keys`. Direct light
// only, one sample through each pixel centre, and no vignetting (otherwise each sample's
// aperture point changes the pixel's etendue): the transient is exact and the same in
// every frame, so only the pixel model's temporal noise differs between frames.
std::string scene(const std::string& sensor_keys,
                  const std::string& plane_transform = R"({"translation_m": [0, 0, 3]})") {
    return R"({"seed": 5, "frames": {"count": 100, "rate_hz": 30},
      "objects": [{"shape": "plane", "size_m": [80, 80], "transform": )" +
           plane_transform + R"(,
                   "material": {"model": "lambertian", "base_color": [0.8, 0.8, 0.8]}}],
      "sensors": [{"name": "tof", "type": "tof_cw", "width": 32, "height": 24,
                   "intrinsics": {"fx": 40, "fy": 40, "cx": 15.5, "cy": 11.5},
                   "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
                   "render": {"max_bounces": 1, "samples_per_pixel": 1, "pixel_filter": "point"},
                   "lens": {"vignetting": false},
                   )" +
           sensor_keys + "}]}";
}

// The scene of one test and its sensor, ready to capture frames.
class Rig {
  public:
    explicit Rig(const std::string& text) {
        const std::filesystem::path path = m_dir.write("scene.json", text);
        m_file = scenes::load_scene_file(path, [&](const sim::Params& block, std::size_t) {
            m_sensor = sensors::make_sensor(block);
        });
        m_scene = std::make_unique<sim::Scene>(std::move(m_file.world));
    }

    TofFrame frame(std::int64_t index) const {
        sensors::FrameRequest request;
        request.frame = index;
        request.time_s = static_cast<double>(index) / m_file.frames.rate_hz;
        request.seed = m_file.seed;
        sim::Frame f = std::move(m_sensor->capture(*m_scene, request).front().frame);
        nlohmann::json meta = f.metadata();
        return make_tof_frame(
            FrameFile{std::move(f), std::move(meta), "render.exr", "render.json"});
    }

  private:
    testing::ScratchDir m_dir;
    scenes::SceneFile m_file;
    std::unique_ptr<sensors::Sensor> m_sensor;
    std::unique_ptr<sim::Scene> m_scene;
};

sim::Frame estimate(const TofFrame& frame, const TofEstimatorOptions& options = {}) {
    return CwTofEstimator(frame.calibration, options).estimate(frame);
}

double circular(double x, double y, double period) {
    const double d = std::fmod(std::abs(x - y), period);
    return std::min(d, period - d);
}

// Noise off and a fine ADC: K = 10000 DN/e-, 32 bits, a full well that never clips.
constexpr const char* kExactPixel =
    R"("pixel": {"noise": false, "gain_dn_per_e": 10000, "adc_bits": 32, "full_well_e": 1e12})";

// The largest range error DN rounding can cause at amplitude A (e-) and gain K: each tap is
// off by at most 1/(2K) e-, and d phi = sum_k g_k dq_k with |g_k| <= 2 / (N A), so
// |d phi| <= N (2 / (N A)) / (2 K) = 1 / (A K) rad, i.e. c / (4 pi f A K) metres.
double quantisation_bound_m(double frequency_hz, double amplitude_e, double gain) {
    return kC / (4.0 * sim::kPi * frequency_hz * amplitude_e * gain);
}

TEST(CwTofRender, PlaneAtAKnownDistanceDecodesToTheTrueRange) {
    for (const char* taps : {R"("taps": 4)", R"("taps": 3)", R"("taps": 2)",
                             R"("taps": 4, "tap_phase_deg": [10, 95, 200, 330])"}) {
        const Rig rig(scene(fmt::format(R"("modulation_hz": 20e6, "exposure_s": 1e-3, {}, {})",
                                        taps, kExactPixel)));
        const TofFrame frame = rig.frame(0);
        const sim::Frame out = estimate(frame);
        const auto range = out.floats("range");
        const auto amplitude = out.floats("amplitude");
        const std::vector<float>& truth = *frame.ground_truth_range_m;
        double worst = 0.0;
        for (int p = 0; p < kW * kH; ++p) {
            // The tolerance is 1e-4 m: the rounding bound (below 1e-5 m, checked here), the
            // float32 ground truth (2.4e-7 m at 3 m) and the float hit points behind the
            // path lengths (~1e-6 m) are all far below it.
            ASSERT_LT(quantisation_bound_m(20e6, amplitude[p], 10000.0), 1e-5) << p;
            ASSERT_EQ(out.uints("valid")[p], 1u) << taps << " pixel " << p;
            worst = std::max(worst, std::abs(static_cast<double>(range[p]) - truth[p]));
        }
        EXPECT_LT(worst, 1e-4) << taps;
        std::printf("[ figures  ] %s: plane at 3 m, max |range - truth| = %.3g m\n", taps, worst);
    }
}

TEST(CwTofRender, WrapsAt80MHzAndThreeFrequenciesUnwrapIt) {
    // A plane 2.5 m away, beyond c / (2 f) = 1.874 m at 80 MHz: one frequency gives the
    // range modulo 1.874 m.
    const Rig near(
        scene(fmt::format(R"("modulation_hz": 80e6, "exposure_s": 1e-3, {})", kExactPixel),
              R"({"translation_m": [0, 0, 2.5]})"));
    const TofFrame wrapped = near.frame(0);
    const sim::Frame one = estimate(wrapped);
    const double r80 = kC / 160e6;
    for (int p = 0; p < kW * kH; ++p) {
        const double truth = (*wrapped.ground_truth_range_m)[p];
        ASSERT_GT(truth, r80);
        EXPECT_LT(circular(one.floats("range")[p], std::fmod(truth, r80), r80), 1e-4) << p;
        EXPECT_EQ(one.floats("range")[p], one.floats("f0.range_wrapped")[p]);
    }
    // A plane turned 50 degrees about y spans 5.5 to 16 m: every frequency wraps (80, 16 and
    // 120 MHz: 1.87, 9.37 and 1.25 m), the unwrapped range (R_u = 18.7 m) is right.
    const Rig slanted(scene(
        fmt::format(R"("modulation_hz": [80e6, 16e6, 120e6], "exposure_s": 1e-2, {})", kExactPixel),
        R"({"translation_m": [0, 0, 8], "rotation_deg": [0, 50, 0]})"));
    const TofFrame frame = slanted.frame(0);
    const sim::Frame out = estimate(frame);
    double worst = 0.0, lo = sim::kInf, hi = 0.0;
    for (int p = 0; p < kW * kH; ++p) {
        const double truth = (*frame.ground_truth_range_m)[p];
        lo = std::min(lo, truth);
        hi = std::max(hi, truth);
        ASSERT_EQ(out.uints("valid")[p], 1u) << p;
        worst = std::max(worst, std::abs(out.floats("range")[p] - truth));
    }
    EXPECT_LT(lo, 6.0);
    EXPECT_GT(hi, 15.0);
    EXPECT_LT(worst, 1e-3);  // m, the requirement; rounding alone gives ~1e-5 m
    std::printf("[ figures  ] 80/16/120 MHz, ranges %.2f..%.2f m: max |error| = %.3g m\n", lo, hi,
                worst);
}

TEST(CwTofRender, OffsetEmitterIsAccountedFor) {
    // Emitter 8 cm beside the lens: the half path overstates the range by up to 4 cm.
    const Rig rig(scene(fmt::format(R"("modulation_hz": [20e6, 100e6], "exposure_s": 1e-3,
                                       "emitter": {{"offset_m": [0.08, 0, 0]}}, {})",
                                    kExactPixel),
                        R"({"translation_m": [0, 0, 1.5]})"));
    const TofFrame frame = rig.frame(0);
    ASSERT_TRUE(frame.camera.has_value());
    const sim::Frame out = estimate(frame);
    double worst = 0.0, half_path_error = 0.0;
    for (int p = 0; p < kW * kH; ++p) {
        const double truth = (*frame.ground_truth_range_m)[p];
        ASSERT_EQ(out.uints("valid")[p], 1u) << p;
        worst = std::max(worst, std::abs(out.floats("range")[p] - truth));
        half_path_error =
            std::max(half_path_error, std::abs(out.floats("f0.range_wrapped")[p] - truth));
    }
    EXPECT_LT(worst, 1e-4);            // m, as for the centred emitter
    EXPECT_GT(half_path_error, 1e-3);  // the correction matters
}

TEST(CwTofRender, RangeNoiseMatchesTheShotAndReadNoisePrediction) {
    // Prediction (cw_demodulation.cpp): with 4 even taps, sample k has variance
    // var_k = q_k + s^2, q_k = B + A cos(phi - theta_k) (shot noise on signal, ambient and
    // dark charge alike), s^2 = read_noise^2 + 1/(12 K^2) (read noise and DN rounding, in
    // e-^2). The phase is phi = atan2(b, a) with a = (2/N) sum q_k cos theta_k and
    // b = (2/N) sum q_k sin theta_k, so d phi = (2 / (N A)) sum_k sin(theta_k - phi) dq_k and
    //   var(phi) = 4 / (N^2 A^2) sum_k sin^2(theta_k - phi) (B + s^2 + A cos(phi - theta_k))
    //            = 4 / (N^2 A^2) (N / 2) (B + s^2)        (the cos term sums to 0 for N = 4)
    //   sigma_range = c / (4 pi f) sqrt(2 (B + s^2) / N) / A.
    // B and A per pixel come from a noise-free render of the same scene (K = 64: rounding
    // 1/128 e-). Dark current adds to B only. Pooling z = (range - noise-free range) /
    // sigma_range over 768 pixels x 2 frames = 1536 samples, std(z) has a relative standard
    // error of 1 / sqrt(2 * 1536) = 1.8%, so the 10% bound is 5.5 standard errors; the
    // first-order formula's own error, ~sigma_phi^2 (< 0.02 rad^2 here), is below 2%.
    const double f = 20e6, read_noise = 15.0, gain = 1.0;
    const std::string common = R"("modulation_hz": 20e6, "exposure_s": {},
        "pixel": {{"noise": {}, "gain_dn_per_e": {}, "read_noise_e": 15, "dark_current_e_s": 2e5,
                  "black_level_dn": 100, "adc_bits": 24, "full_well_e": 1e9}})";
    TofEstimatorOptions lenient;
    lenient.min_amplitude_e = 0.0;
    const double s2 = read_noise * read_noise + 1.0 / (12.0 * gain * gain);
    for (double exposure : {0.2e-3, 0.6e-3, 2e-3, 8e-3}) {
        const Rig reference(scene(fmt::format(fmt::runtime(common), exposure, "false", 64),
                                  R"({"translation_m": [0, 0, 2]})"));
        const Rig noisy(scene(fmt::format(fmt::runtime(common), exposure, "true", gain),
                              R"({"translation_m": [0, 0, 2]})"));
        const TofFrame ref_frame = reference.frame(0);
        ASSERT_EQ(ref_frame.taps, reference.frame(1).taps) << "the expected values vary by frame";
        const sim::Frame ref = estimate(ref_frame);
        double sum = 0.0, sum2 = 0.0, sigma_ratio = 0.0, amplitude = 0.0, offset = 0.0;
        int n = 0;
        for (std::int64_t index : {0, 1}) {
            const sim::Frame out = estimate(noisy.frame(index), lenient);
            for (int p = 0; p < kW * kH; ++p) {
                const double a = ref.floats("amplitude")[p];
                const double b = ref.floats("intensity")[p];
                const double predicted =
                    kC / (4.0 * sim::kPi * f) * std::sqrt(2.0 * (b + s2) / 4.0) / a;
                const double z = (out.floats("range")[p] - ref.floats("range")[p]) / predicted;
                ASSERT_TRUE(std::isfinite(z)) << p;
                sum += z;
                sum2 += z * z;
                sigma_ratio += out.floats("range_sigma")[p] / predicted;
                amplitude += a;
                offset += b;
                ++n;
            }
        }
        const double mean = sum / n;
        const double std_z = std::sqrt(sum2 / n - mean * mean);
        EXPECT_NEAR(std_z, 1.0, 0.10) << "exposure " << exposure;
        EXPECT_NEAR(mean, 0.0, 0.1) << "exposure " << exposure;  // 4 standard errors
        // The estimator's own range_sigma, from the noisy fitted B and A, agrees on average.
        EXPECT_NEAR(sigma_ratio / n, 1.0, 0.05) << "exposure " << exposure;
        std::printf(
            "[ figures  ] exposure %.1f ms: mean A %.0f e-, B %.0f e-, measured/predicted "
            "range std %.3f, estimator sigma/predicted %.3f\n",
            exposure * 1e3, amplitude / n, offset / n, std_z, sigma_ratio / n);
    }
}

// The median |range - truth| of a flat plane at 6 m seen with the sensor's default
// render (4 box-filter samples per pixel, the default f/1.2 lens) and sampler `sampler`
// ("" for the default), noise off, a fine ADC and a long exposure.
double plane_at_6m_median_error(const std::string& sampler) {
    const std::string render =
        sampler.empty() ? "" : fmt::format(R"("render": {{"sampler": "{}"}},)", sampler);
    const Rig rig(R"({"seed": 5,
      "objects": [{"shape": "plane", "size_m": [80, 80], "transform": {"translation_m": [0, 0, 6]},
                   "material": {"model": "lambertian", "base_color": [0.8, 0.8, 0.8]}}],
      "sensors": [{"name": "tof", "type": "tof_cw", "width": 32, "height": 24,
                   "intrinsics": {"fx": 40, "fy": 40, "cx": 15.5, "cy": 11.5},
                   "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}, )" +
                  render + R"( "modulation_hz": [80e6, 16e6, 120e6], "exposure_s": 2e-2, )" +
                  kExactPixel + "}]}");
    const TofFrame frame = rig.frame(0);
    const sim::Frame out = estimate(frame);
    std::vector<double> errors;
    for (int p = 0; p < kW * kH; ++p) {
        EXPECT_EQ(out.uints("valid")[p], 1u) << p;
        errors.push_back(std::abs(out.floats("range")[p] - (*frame.ground_truth_range_m)[p]));
    }
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    const double median = errors[errors.size() / 2];
    std::printf("[ figures  ] plane at 6 m, default render, sampler %s: median |error| = %.3g m\n",
                sampler.empty() ? "(default)" : sampler.c_str(), median);
    return median;
}

TEST(CwTofRender, PlaneAt6mWithTheDefaultBoxFilterIsCleanWithoutNoise) {
    // A real pixel integrates its footprint: with the default sampler, 4 samples per
    // pixel give the footprint's mean range to within the issue's 0.3 mm (median). What
    // remains is mostly that the footprint's mean range exceeds the centre's, the
    // ground truth, by the range's curvature: d^2 (r_xx + r_yy) / 24 for a footprint of
    // d = 1/40 in normalised coordinates, 2 x 6 m / (24 x 40^2) = 0.31 mm on the axis and
    // less off it (measured median 0.17 mm).
    EXPECT_LT(plane_at_6m_median_error(""), 0.3e-3);
    // Independent random points do not: their 4-sample mean position wanders by
    // 0.14 px per axis, the issue's 3 mm (measured 3.5 mm).
    EXPECT_GT(plane_at_6m_median_error("independent"), 1e-3);
}

}  // namespace
}  // namespace depthsim::estimators::tof
