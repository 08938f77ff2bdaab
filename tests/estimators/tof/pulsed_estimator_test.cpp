// The pulsed ToF estimators against analytic truth: a plane at a known distance seen
// by a gated and by a direct (SPAD) tof_pulsed camera, ranges checked pixel by pixel
// against the ground-truth range; pile-up and its Coates correction; bad sidecars.

#include "estimators/tof/gated_ratio.h"
#include "estimators/tof/pulsed_calibration.h"
#include "estimators/tof/pulsed_tof_estimator.h"
#include "estimators/tof/spad_peak.h"
#include "scenes/scene_file.h"
#include "sensors/registry.h"
#include "sim/error.h"
#include "sim/scene.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace depthsim::estimators::tof {
namespace {

constexpr double kC = 299792458.0;

struct Capture {
    sim::Frame frame;      // the frame itself
    sim::Frame histogram;  // direct mode: <frame>_histogram
};

// Loads a scene file from `text` (as the CLI does) and captures frame `frame` of its
// only sensor.
Capture capture(const std::string& text, std::int64_t frame = 0) {
    testing::ScratchDir dir;
    const auto path = dir.write("scene.json", text);
    std::vector<std::unique_ptr<sensors::Sensor>> built;
    scenes::SceneFile file =
        scenes::load_scene_file(path, [&](const sim::Params& block, std::size_t) {
            built.push_back(sensors::make_sensor(block));
        });
    const sim::Scene scene(std::move(file.world));
    sensors::FrameRequest request;
    request.frame = frame;
    request.seed = file.seed;
    std::vector<sensors::SensorFrame> views = built.at(0)->capture(scene, request);
    Capture out{std::move(views.at(0).frame), {}};
    if (views.size() > 1) out.histogram = std::move(views.at(1).frame);
    return out;
}

// A 16x12 camera 3 m in front of a large matte plane (ranges 3.00 ... 3.35 m), with
// `sensor` the mode-specific keys. Every sample goes through the pixel centre, so the
// ground-truth range of the centre ray is what the pixel measures; one bounce.
std::string plane_scene(const std::string& sensor, const std::string& lights = "[]",
                        double distance_m = 3.0) {
    return R"({"seed": 5,
      "objects": [{"shape": "plane", "size_m": [40, 40],
                   "transform": {"translation_m": [0, 0, )" +
           std::to_string(distance_m) + R"(]},
                   "material": {"base_color": [0.6, 0.6, 0.6], "roughness": 1}}],
      "lights": )" +
           lights + R"(,
      "sensors": [{"name": "tof", "type": "tof_pulsed", "width": 16, "height": 12,
                   "intrinsics": {"fx": 20, "fy": 20, "cx": 7.5, "cy": 5.5},
                   "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
                   "render": {"samples_per_pixel": 1, "max_bounces": 1, "pixel_filter": "point"},
                   )" +
           sensor + "}]}";
}

const char* kNirAmbient = R"([{"type": "ambient", "band": "nir", "radiance_w_m2_sr": 0.02}])";
// For the SPAD: ~0.001 ambient photons per 100 ps bin, 0.4 over the histogram.
const char* kWeakNirAmbient = R"([{"type": "ambient", "band": "nir", "radiance_w_m2_sr": 2e-4}])";

// Gated, no noise, 1 DN per electron and an ADC that never clips; 100 um pixels and
// a 60 degree beam, so that a 50 W peak gives ~1e5 e- per frame at 3 m.
std::string gated(const std::string& extra) {
    return R"("mode": "gated", "repetitions": 5000, "emitter": {"power_w": 50, "fov_deg": 60},
        "pixel": {"noise": false, "gain_dn_per_e": 1, "adc_bits": 32, "full_well_e": 1e12,
                  "pitch_m": 100e-6}, )" +
           extra;
}

struct RangeErrors {
    double max_abs = 0.0;
    double mean = 0.0;
    int valid = 0;
};

RangeErrors range_errors(const sim::Frame& estimate, const sim::Frame& truth) {
    RangeErrors e;
    const auto range = estimate.floats("range");
    const auto gt = truth.floats("range");
    for (std::size_t i = 0; i < range.size(); ++i) {
        if (!std::isfinite(range[i])) continue;
        const double d = range[i] - gt[i];
        e.max_abs = std::max(e.max_abs, std::fabs(d));
        e.mean += d;
        ++e.valid;
    }
    if (e.valid > 0) e.mean /= e.valid;
    return e;
}

sim::Frame estimate(const sim::Frame& raw, const sim::Frame& with_sidecar,
                    const PulsedEstimatorOptions& options = {}) {
    return estimate_pulsed(raw, with_sidecar.metadata(), "000000.json", options);
}

double min_channel(const sim::Frame& f, const char* name) {
    double m = INFINITY;
    for (float v : f.floats(name)) m = std::min<double>(m, v);
    return m;
}

TEST(GatedRatio, TwoGatesRecoverThePlaneRangeWithBackgroundSubtraction) {
    // 30 ns rectangular pulse, gates [0, 30) and [30, 60) ns: ranges 0 ... 4.5 m.
    const Capture c = capture(plane_scene(gated(R"("pulse_width_s": 30e-9)"), kNirAmbient));
    const sim::Frame e = estimate(c.frame, c.frame);
    const RangeErrors err = range_errors(e, c.frame);
    EXPECT_EQ(err.valid, 16 * 12);
    // The ambient light is really there and is removed by the background exposure.
    const double background = min_channel(e, "background");
    const double signal = min_channel(e, "signal");
    std::printf(
        "measured: gated 2-gate max |range error| %.3g m, signal >= %.4g e-, "
        "background >= %.4g e-\n",
        err.max_abs, signal, background);
    EXPECT_GT(background, 100.0);
    // DN quantisation is the only error without noise: each DN is within 0.5 e- of its
    // mean (K = 1), so the ratio moves by at most 3 x 0.5 / S (two gates and the
    // background) and the range by 4.5 m x 1.5 / S; S > 1e5 e- gives < 7e-5 m, well
    // inside the required 1e-3 m.
    EXPECT_GT(signal, 1e5);
    EXPECT_LT(err.max_abs, 1e-3);
}

TEST(GatedRatio, ThreeGatesUseTheBrightestPairAndMatchTheClosedForm) {
    // 10 ns pulse, gates 0-10, 10-20, 20-30 ns; the plane at 2.2 m (14.7 ns): the pulse
    // straddles gates 1 and 2 in every pixel.
    const Capture c =
        capture(plane_scene(gated(R"("pulse_width_s": 10e-9, "gates": 3)"), kNirAmbient, 2.2));
    const sim::Frame e = estimate(c.frame, c.frame);
    const RangeErrors err = range_errors(e, c.frame);
    EXPECT_EQ(err.valid, 16 * 12);
    std::printf("measured: gated 3-gate max |range error| %.3g m\n", err.max_abs);
    EXPECT_LT(err.max_abs, 1e-3);  // quantisation as above (range window 1.5 m here)
    // The closed form tau = g_j + w Q'_{j+1} / (Q'_j + Q'_{j+1}) and the bisection agree.
    const PulsedCalibration cal = read_pulsed_calibration(c.frame.metadata(), "000000.json");
    const std::vector<double> q = {0.0, 700.0, 300.0};
    const GatedEstimate g = gated_delay(q, 0.0, cal, 0.0);
    EXPECT_EQ(g.pair, 1);
    EXPECT_NEAR(g.delay_s, 10e-9 + 10e-9 * 0.3, 1e-18);  // bisection to 80 halvings
}

TEST(GatedRatio, SmoothPulsesAreInvertedThroughTheirRatioCurve) {
    // A Gaussian and a trapezoid pulse make the ratio an S-curve, not a line: the
    // bisection on the model ratio inverts it exactly.
    for (const char* shape : {R"("pulse_shape": "gaussian", "pulse_width_s": 20e-9,
                                 "gate_width_s": 30e-9, "gate_delays_s": [0, 30e-9])",
                              R"("pulse_shape": "trapezoid", "pulse_width_s": 30e-9,
                                 "pulse_rise_s": 10e-9)"}) {
        const Capture c = capture(plane_scene(gated(shape), kNirAmbient));
        const sim::Frame e = estimate(c.frame, c.frame);
        const RangeErrors err = range_errors(e, c.frame);
        EXPECT_EQ(err.valid, 16 * 12) << shape;
        std::printf("measured: gated smooth pulse max |range error| %.3g m\n", err.max_abs);
        EXPECT_LT(err.max_abs, 1e-3) << shape;  // quantisation as above
    }
}

TEST(GatedRatio, OutsideTheWindowIsInvalid) {
    // 10 ns pulse and 2 gates: ranges 0 ... 1.5 m; the plane at 3 m returns after both
    // gates closed.
    const Capture c = capture(plane_scene(gated(R"("pulse_width_s": 10e-9)"), kNirAmbient, 3.0));
    const sim::Frame e = estimate(c.frame, c.frame);
    for (std::size_t i = 0; i < e.pixel_count(); ++i) {
        ASSERT_EQ(e.uints("valid")[i], 0u);
        ASSERT_NE(e.uints("invalid_reason")[i], 0u);
        ASSERT_TRUE(std::isnan(e.floats("range")[i]));
    }
}

TEST(GatedRatio, GatesClippedAtFullWellAreSaturatedNotRanged) {
    // The same plane with a 2000 e- full well: the gates (> 1e5 e-) clip there, far
    // below the 32-bit ADC's top, so their ratio means nothing; the pixels must be
    // invalid as saturated, not ranged. With a full well above the signal, they range.
    const std::string clipped = R"("mode": "gated", "repetitions": 5000, "pulse_width_s": 30e-9,
        "emitter": {"power_w": 50, "fov_deg": 60},
        "pixel": {"noise": false, "gain_dn_per_e": 1, "adc_bits": 32, "full_well_e": 2000,
                  "pitch_m": 100e-6})";
    const Capture c = capture(plane_scene(clipped, kNirAmbient));
    const sim::Frame e = estimate(c.frame, c.frame);
    for (std::size_t i = 0; i < e.pixel_count(); ++i) {
        ASSERT_EQ(e.uints("valid")[i], 0u) << i;
        ASSERT_NE(e.uints("invalid_reason")[i] & kPulsedSaturated, 0u) << i;
        ASSERT_TRUE(std::isnan(e.floats("range")[i])) << i;
    }
}

// Direct: 100 ps bins, a 400 ps FWHM Gaussian pulse, 40 ps jitter; first-photon
// (dead time >= cycle); no dark counts; 100 um pixels and a 60 degree beam: about
// 0.016 signal photons per cycle per watt of peak power at 3 m.
std::string direct(double power_w, const std::string& extra = "") {
    return R"("mode": "direct", "bins": 400, "bin_width_s": 100e-12, "cycles": 20000,
        "pulse_shape": "gaussian", "pulse_width_s": 400e-12,
        "emitter": {"power_w": )" +
           std::to_string(power_w) + R"(, "fov_deg": 60},
        "pixel": {"pitch_m": 100e-6},
        "spad": {"pde": 0.2, "dark_count_rate_hz": 0, "dead_time_s": 1e-6,
                 "jitter_rms_s": 40e-12, "noise": false})" +
           extra;
}

TEST(DirectPeak, PeakBinIsTheBinOfTheRoundTripAndCentroidRefinesIt) {
    const Capture c = capture(plane_scene(direct(0.5)));
    const auto gt = c.frame.floats("range");
    const auto signal = c.frame.floats("spad.signal_per_cycle");
    int checked = 0;
    for (std::size_t i = 0; i < c.frame.pixel_count(); ++i) {
        // The pulse centre arrives at 2 range / c + w / 2 after the trigger.
        const double t = 2.0 * gt[i] / kC + 200e-12;
        const double bin = t / 100e-12;
        if (std::fabs(bin - std::round(bin)) < 0.05) continue;  // a tie between two bins
        int peak = 0;
        float best = -1.0f;
        for (int b = 0; b < 400; ++b) {
            const float v = c.histogram.floats(fmt::format("hist.b{:04d}", b))[i];
            if (v > best) best = v, peak = b;
        }
        ASSERT_EQ(peak, static_cast<int>(std::floor(bin))) << i;
        ++checked;
    }
    EXPECT_GT(checked, 100);
    // Low flux (< 0.05 photons per cycle): pile-up is negligible even uncorrected.
    EXPECT_LT(*std::max_element(signal.begin(), signal.end()), 0.05);
    PulsedEstimatorOptions options;
    const RangeErrors err = range_errors(estimate(c.histogram, c.frame, options), c.frame);
    EXPECT_EQ(err.valid, 16 * 12);
    std::printf("measured: direct centroid max |range error| %.3g m (bin = %.3g m of range)\n",
                err.max_abs, 0.5 * kC * 100e-12);
    // Noise-free, Coates-corrected, a symmetric pulse: the centroid of a Gaussian
    // sampled at 100 ps with sigma_total = 176 ps is exact to ~1e-9 of a bin; the
    // linear interpolation of nothing (analytic profile) adds none. 1e-4 m is 1/150 of
    // a bin (15 mm of range).
    EXPECT_LT(err.max_abs, 1e-4);
    options.refinement = PeakRefinement::kParabolic;
    const RangeErrors parabolic = range_errors(estimate(c.histogram, c.frame, options), c.frame);
    std::printf("measured: direct parabolic max |range error| %.3g m\n", parabolic.max_abs);
    // A parabola through three samples of a Gaussian 1.76 bins wide is biased by up to
    // ~5% of a bin: 1.5 mm; below 3 mm.
    EXPECT_LT(parabolic.max_abs, 3e-3);
    options.refinement = PeakRefinement::kNone;
    const RangeErrors none = range_errors(estimate(c.histogram, c.frame, options), c.frame);
    EXPECT_LT(none.max_abs, 0.5 * 0.5 * kC * 100e-12 + 1e-9);  // half a bin
}

TEST(DirectPeak, PileUpPullsThePeakEarlyAndCoatesRestoresIt) {
    PulsedEstimatorOptions raw_peak;
    raw_peak.pileup_correction = false;
    const Capture low = capture(plane_scene(direct(0.5), kWeakNirAmbient));
    const Capture high = capture(plane_scene(direct(100.0), kWeakNirAmbient));
    const auto signal = high.frame.floats("spad.signal_per_cycle");
    // Strong pile-up: > 1.5 signal photons per cycle in every pixel (a detection in
    // > 78% of the cycles), but < 6, so > e^-6 of the cycles (~50) stay armed through
    // the pulse and Coates has counts to work with.
    EXPECT_GT(*std::min_element(signal.begin(), signal.end()), 1.5);
    EXPECT_LT(*std::max_element(signal.begin(), signal.end()), 6.0);
    std::printf("measured: high flux %.3g ... %.3g signal photons per cycle\n",
                *std::min_element(signal.begin(), signal.end()),
                *std::max_element(signal.begin(), signal.end()));
    const RangeErrors low_raw =
        range_errors(estimate(low.histogram, low.frame, raw_peak), low.frame);
    const RangeErrors high_raw =
        range_errors(estimate(high.histogram, high.frame, raw_peak), high.frame);
    const RangeErrors high_coates = range_errors(estimate(high.histogram, high.frame), high.frame);
    std::printf(
        "measured: mean range error uncorrected low flux %.4g m, high flux %.4g m; "
        "Coates high flux max %.3g m\n",
        low_raw.mean, high_raw.mean, high_coates.max_abs);
    // The first photon of a > 1.5-photon pulse comes from its leading edge: the
    // uncorrected centroid moves by a good fraction of sigma (176 ps = 26 mm) early.
    EXPECT_LT(high_raw.mean - low_raw.mean, -0.01);
    EXPECT_LT(std::fabs(low_raw.mean), 2e-3);  // low flux: small pile-up bias, < 2 mm
    // Coates inverts the expected first-photon histogram exactly (float32 counts and
    // the armed-cycle cut-off in the far tail aside): < 1 mm, 1/15 of a bin.
    EXPECT_EQ(high_coates.valid, 16 * 12);
    EXPECT_LT(high_coates.max_abs, 1e-3);
}

TEST(DirectPeak, NoisyRangesScatterAsTheirSigmaSays) {
    std::string text = plane_scene(direct(0.5), kWeakNirAmbient);
    text.replace(text.find("\"noise\": false"), 14, "\"noise\": true");
    const Capture c = capture(text);
    const sim::Frame e = estimate(c.histogram, c.frame);
    const auto range = e.floats("range");
    const auto sigma = e.floats("range_sigma");
    const auto gt = c.frame.floats("range");
    double chi2 = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < range.size(); ++i) {
        if (!std::isfinite(range[i])) continue;
        const double z = (range[i] - gt[i]) / sigma[i];
        chi2 += z * z;
        ++n;
    }
    ASSERT_GT(n, 180);
    std::printf("measured: direct noisy chi2 / n = %.3f over %d pixels\n", chi2 / n, n);
    // range_sigma is the Poisson std of the centroid; chi2 / n near 1 (the Coates
    // variance is approximated by the counts' own, so allow 0.5 ... 2).
    EXPECT_GT(chi2 / n, 0.5);
    EXPECT_LT(chi2 / n, 2.0);
}

TEST(PulsedEstimatorErrors, BadSidecarNamesFileAndPath) {
    const Capture c = capture(plane_scene(gated(R"("pulse_width_s": 30e-9)")));
    const auto error = [&](const std::function<void(nlohmann::json&)>& edit) {
        nlohmann::json meta = c.frame.metadata();
        edit(meta);
        try {
            estimate_pulsed(c.frame, meta, "f.json", {});
        } catch (const sim::ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(error([](nlohmann::json& m) { m["sensor_type"] = "tof_cw"; }),
              "f.json: /sensor_type: must be one of \"tof_pulsed\", got \"tof_cw\"");
    EXPECT_EQ(error([](nlohmann::json& m) { m["tof"]["mode"] = "lidar"; }),
              "f.json: /tof/mode: must be one of \"gated\", \"direct\", got \"lidar\"");
    EXPECT_EQ(error([](nlohmann::json& m) { m["tof"]["pulse_width_s"] = -1; }),
              "f.json: /tof/pulse_width_s: must be > 0, got -1");
    EXPECT_EQ(error([](nlohmann::json& m) { m["tof"]["gate_start_s"] = {0.0}; }),
              "f.json: /tof/gate_start_s: must be an array of 2 to 16 gate starts (s), got [0.0]");
    EXPECT_EQ(error([](nlohmann::json& m) {
                  m["tof"]["gate_width_s"] = {1e-8, 0.0};
              }),
              "f.json: /tof/gate_width_s/1: must be > 0, got 0.0");
    EXPECT_EQ(error([](nlohmann::json& m) { m["tof"].erase("gain_dn_per_e"); }),
              "f.json: /tof/gain_dn_per_e: is required");
    EXPECT_EQ(error([](nlohmann::json& m) { m.erase("tof"); }),
              "f.json: /tof: is required (an object)");
    EXPECT_EQ(error([](nlohmann::json& m) { m["tof"]["mode"] = "direct"; }),
              "f.json: /tof/bins: is required");
    sim::Frame no_gate1(c.frame.width(), c.frame.height());
    no_gate1.add_uint("tof.gate0", "DN", "");
    try {
        estimate_pulsed(no_gate1, c.frame.metadata(), "f.json", {});
        ADD_FAILURE() << "no error";
    } catch (const sim::ConfigError& e) {
        EXPECT_EQ(
            std::string(e.what()),
            "f.json: the frame has no channel tof.gate1 (the sidecar's /tof block asks for it)");
    }
    PulsedEstimatorOptions bad;
    bad.confidence_tolerance_m = 0.0;
    EXPECT_THROW(estimate_pulsed(c.frame, c.frame.metadata(), "f.json", bad), sim::UsageError);
}

TEST(SpadPeak, CoatesInvertsTheFirstPhotonHistogram) {
    // h_b = N q_b prod_{j<b} (1 - q_j) for known lambda_b: Coates returns lambda_b.
    const std::vector<double> lambda = {0.1, 0.5, 2.0, 0.3, 0.05};
    std::vector<double> h(lambda.size()), back(lambda.size());
    double armed = 1000.0;
    for (std::size_t b = 0; b < lambda.size(); ++b) {
        h[b] = armed * (1.0 - std::exp(-lambda[b]));
        armed -= h[b];
    }
    coates_correction(h, 1000.0, 5, back);
    for (std::size_t b = 0; b < lambda.size(); ++b) EXPECT_NEAR(back[b], lambda[b], 1e-12) << b;
}

}  // namespace
}  // namespace depthsim::estimators::tof
