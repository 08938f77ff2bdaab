// The tof_pulsed sensor through the scene-file path: channels and sidecar, the
// gated model against its closed form, SPAD histograms of ambient and dark counts
// against the geometric law, PDE scaling, noise statistics against the noise-free
// expectation, determinism across thread counts, and every rejected parameter.

#include "scenes/scene_file.h"
#include "sensors/registry.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/scene.h"
#include "tests/support/scene_loading.h"
#include "tests/support/test_support.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace depthsim::sensors {
namespace {

constexpr double kC = 299792458.0;

using testing::load_scene;
using testing::LoadedScene;

std::vector<SensorFrame> capture(const LoadedScene& l, std::int64_t frame = 0) {
    FrameRequest request;
    request.frame = frame;
    request.seed = l.seed;
    return l.sensors.at(0)->capture(*l.scene, request);
}

// 16x12 pixels, 3 m from a matte plane (or nothing: `objects` "[]"), one bounce,
// samples through the pixel centres.
const char* kPlane = R"([{"shape": "plane", "size_m": [40, 40],
    "transform": {"translation_m": [0, 0, 3]},
    "material": {"base_color": [0.6, 0.6, 0.6], "roughness": 1}}])";
const char* kCentreRays = R"({"samples_per_pixel": 1, "max_bounces": 1, "pixel_filter": "point"})";

std::string scene(const std::string& sensor, const std::string& lights = "[]",
                  const std::string& objects = kPlane, const std::string& render = kCentreRays) {
    return R"({"seed": 11, "objects": )" + objects + R"(, "lights": )" + lights + R"(,
      "sensors": [{"name": "tof", "type": "tof_pulsed", "width": 16, "height": 12,
                   "intrinsics": {"fx": 20, "fy": 20, "cx": 7.5, "cy": 5.5},
                   "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
                   "render": )" +
           render + ", " + sensor + "}]}";
}

const char* kNirAmbient = R"([{"type": "ambient", "band": "nir", "radiance_w_m2_sr": 0.02}])";

std::string noise_free_gated(const std::string& extra = "") {
    return R"("mode": "gated", "pulse_width_s": 30e-9, "repetitions": 1000,
        "emitter": {"power_w": 20},
        "pixel": {"noise": false, "gain_dn_per_e": 1, "adc_bits": 32, "full_well_e": 1e12})" +
           extra;
}

TEST(TofPulsedGated, GatesFollowTheClosedFormOfARectangularPulse) {
    const LoadedScene l = load_scene(scene(noise_free_gated(), kNirAmbient));
    const std::vector<SensorFrame> frames = capture(l);
    ASSERT_EQ(frames.size(), 1u);
    const sim::Frame& f = frames[0].frame;
    const auto g0 = f.uints("tof.gate0"), g1 = f.uints("tof.gate1"), bg = f.uints("tof.background");
    const auto range = f.floats("range");
    const auto path = f.floats("tof.path_direct_m");
    for (std::size_t i = 0; i < f.pixel_count(); ++i) {
        // Delay tau = 2 r / c; gate 0 sees (w - tau), gate 1 sees tau of each pulse, on top
        // of the same background: (G1 - B) / (G0 + G1 - 2B) = tau / w, to DN rounding.
        const double tau = 2.0 * range[i] / kC;
        const double s = double(g0[i]) + g1[i] - 2.0 * bg[i];
        EXPECT_NEAR((double(g1[i]) - bg[i]) / s, tau / 30e-9, 2.0 / s) << i;
        EXPECT_NEAR(path[i], 2.0 * range[i], 1e-5) << i;  // emitter at the lens
        EXPECT_NEAR(f.floats("tof.direct_fraction")[i], 1.0, 1e-12);
    }
    const nlohmann::json& tof = f.metadata().at("tof");
    EXPECT_EQ(tof.at("mode"), "gated");
    EXPECT_EQ(tof.at("gate_start_s"), nlohmann::json({0.0, 30e-9}));
    EXPECT_EQ(tof.at("gate_width_s"), nlohmann::json({30e-9, 30e-9}));
    EXPECT_EQ(tof.at("pulse_shape"), "rectangular");
    EXPECT_EQ(tof.at("repetitions"), 1000);
    EXPECT_DOUBLE_EQ(tof.at("peak_power_w").get<double>(), 20.0);
    EXPECT_EQ(f.metadata().at("sensor_type"), "tof_pulsed");
}

TEST(TofPulsedGated, AMovingSensorTakesEachFrameAtThePoseOfItsTime) {
    // Backing away from the plane at 2 m/s: frame 5 at t = 0.5 s (the request's time) is a
    // train of 1000 pulses 1 us apart, [0.5 s, 0.501 s]. Its ground truth and pose are of
    // the train's middle, 1.001 m further back; its gates blur over the 2 mm the sensor moves
    // during it, which for gates linear in the delay is the still sensor at the middle.
    const LoadedScene moving = load_scene(
        scene(noise_free_gated(R"(, "motion": {"velocity_m_s": [0, 0, -2]})"), kNirAmbient));
    FrameRequest request;
    request.frame = 5;
    request.time_s = 0.5;
    request.seed = moving.seed;
    const sim::Frame frame = moving.sensors.at(0)->capture(*moving.scene, request).at(0).frame;
    std::string still = scene(noise_free_gated(), kNirAmbient);
    still.replace(still.find("\"position_m\": [0, 0, 0]"), 23, "\"position_m\": [0, 0, -1.001]");
    still.replace(still.find("\"look_at_m\": [0, 0, 1]"), 22, "\"look_at_m\": [0, 0, -0.001]");
    const LoadedScene reference = load_scene(still);
    const sim::Frame expected =
        reference.sensors.at(0)->capture(*reference.scene, request).at(0).frame;
    for (std::size_t i = 0; i < frame.pixel_count(); ++i) {
        // The plane is 4.001 m away at every pixel centre's depth; the poses agree to rounding.
        EXPECT_NEAR(frame.floats("Z")[i], 4.001, 1e-6) << i;
        EXPECT_NEAR(frame.floats("range")[i], expected.floats("range")[i], 1e-6) << i;
        // A DN's rounding, and the blur's departure from the middle (second order: < 1e-6).
        EXPECT_NEAR(double(frame.uints("tof.gate1")[i]), double(expected.uints("tof.gate1")[i]),
                    1.0 + 1e-6 * expected.uints("tof.gate1")[i])
            << i;
    }
    EXPECT_NEAR(frame.metadata()["world_from_camera"][2][3].get<double>(), -1.001, 1e-12);
    const nlohmann::json& time = frame.metadata()["time"];
    EXPECT_DOUBLE_EQ(time["exposure_start_s"].get<double>(), 0.5);
    EXPECT_NEAR(time["exposure_end_s"].get<double>(), 0.501, 1e-15);
    EXPECT_DOUBLE_EQ(frame.metadata()["tof"]["repetition_period_s"].get<double>(), 1e-6);
}

TEST(TofPulsedGated, NoisyGatesAverageToTheExpectedValues) {
    // Expected DN (noise off) against 20 noisy frames of the same scene: the mean
    // difference over 192 pixels x 20 frames x 3 channels, and the variance against
    // shot noise K^2 q + 1/12 (DN rounding), K = 1.
    const LoadedScene expected = load_scene(scene(noise_free_gated(), kNirAmbient));
    std::string noisy_text = scene(noise_free_gated(), kNirAmbient);
    noisy_text.replace(noisy_text.find("\"noise\": false"), 14, "\"noise\": true");
    const LoadedScene noisy = load_scene(noisy_text);
    double sum_z = 0.0, sum_z2 = 0.0;
    int n = 0;
    for (int frame = 0; frame < 20; ++frame) {
        // The same frame index: the same path samples (the ambient light is Monte
        // Carlo), so only the pixel's temporal noise differs.
        const sim::Frame mean_frame = std::move(capture(expected, frame)[0].frame);
        const sim::Frame f = std::move(capture(noisy, frame)[0].frame);
        for (const char* name : {"tof.gate0", "tof.gate1", "tof.background"}) {
            for (std::size_t i = 0; i < f.pixel_count(); ++i) {
                const double mu = mean_frame.uints(name)[i];
                const double z = (double(f.uints(name)[i]) - mu) / std::sqrt(mu + 1.0 / 12.0);
                sum_z += z, sum_z2 += z * z;
                ++n;
            }
        }
    }
    const double mean_z = sum_z / n, var_z = sum_z2 / n - mean_z * mean_z;
    std::printf("measured: gated noise mean z %.4f, variance ratio %.4f over %d samples\n", mean_z,
                var_z, n);
    // Standard errors: 1 / sqrt(n) for the mean of z, sqrt(2 / n) for its variance;
    // 5 of them (n = 11520: 0.047 and 0.066).
    EXPECT_LT(std::fabs(mean_z), 5.0 / std::sqrt(n));
    EXPECT_NEAR(var_z, 1.0, 5.0 * std::sqrt(2.0 / n));
}

// Direct mode, first-photon (dead time >= cycle), 64 bins of 1 ns, no noise.
std::string spad(const std::string& spad_keys, double power_w = 0.05) {
    return R"("mode": "direct", "bins": 64, "bin_width_s": 1e-9, "cycles": 1000,
        "pulse_width_s": 2e-9, "emitter": {"power_w": )" +
           fmt::format("{}", power_w) + R"(},
        "spad": {)" +
           spad_keys + "}";
}

std::vector<double> histogram_of(const sim::Frame& h, std::size_t pixel, int bins) {
    std::vector<double> out;
    for (int b = 0; b < bins; ++b) out.push_back(h.floats(fmt::format("hist.b{:04d}", b))[pixel]);
    return out;
}

TEST(TofPulsedDirect, DarkCountsAloneGiveAGeometricHistogram) {
    // Nothing in view, no ambient: only dark counts, 2e7 /s = 0.02 per 1 ns bin.
    const LoadedScene l = load_scene(scene(spad(R"("pde": 0.3, "dark_count_rate_hz": 2e7,
        "dead_time_s": 1e-6, "jitter_rms_s": 0, "noise": false)"),
                                           "[]", "[]"));
    const std::vector<SensorFrame> frames = capture(l);
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[1].suffix, "_histogram");
    const double q = 1.0 - std::exp(-0.02);
    for (std::size_t pixel : {0u, 100u, 191u}) {
        const std::vector<double> h = histogram_of(frames[1].frame, pixel, 64);
        for (int b = 0; b < 64; ++b) {
            // N q (1 - q)^b, stored as float32: relative 6e-8.
            const double expected = 1000.0 * q * std::pow(1.0 - q, b);
            EXPECT_NEAR(h[b], expected, 1e-6 * expected) << b;
        }
        EXPECT_NEAR(frames[0].frame.floats("spad.total_counts")[pixel],
                    1000.0 * (1.0 - std::exp(-0.02 * 64)), 1e-3);
        EXPECT_TRUE(std::isinf(frames[0].frame.floats("range")[pixel]));
    }
}

TEST(TofPulsedDirect, AmbientAndDarkCountsAddAndAreGeometricWithoutDeadTimeEffects) {
    // A plane lit by NIR ambient, emitter barely on: ambient + dark flat per bin. With
    // no dead time (0 bins) each bin is independent: N (1 - e^-lambda).
    const LoadedScene l = load_scene(scene(spad(R"("pde": 0.3, "dark_count_rate_hz": 1e6,
        "dead_time_s": 0, "jitter_rms_s": 0, "noise": false)",
                                                1e-12),
                                           kNirAmbient));
    const std::vector<SensorFrame> frames = capture(l);
    const auto background = frames[0].frame.floats("spad.background_per_bin");
    const std::vector<double> h = histogram_of(frames[1].frame, 77, 64);
    EXPECT_GT(background[77], 1e-3);  // the ambient is there
    for (int b = 0; b < 64; ++b) {
        EXPECT_NEAR(h[b], 1000.0 * -std::expm1(-double(background[77])), 2e-4) << b;
    }
}

TEST(TofPulsedDirect, SignalScalesWithPhotonDetectionEfficiency) {
    const auto signal = [](double pde) {
        const LoadedScene l =
            load_scene(scene(spad(fmt::format(R"("pde": {}, "dark_count_rate_hz": 0,
            "dead_time_s": 1e-6, "jitter_rms_s": 0, "noise": false)",
                                              pde))));
        const sim::Frame f = std::move(capture(l)[0].frame);
        return std::vector<float>(f.floats("spad.signal_per_cycle").begin(),
                                  f.floats("spad.signal_per_cycle").end());
    };
    const std::vector<float> low = signal(0.1), high = signal(0.4);
    for (std::size_t i = 0; i < low.size(); ++i) {
        ASSERT_GT(low[i], 0.0f);
        EXPECT_NEAR(high[i] / low[i], 4.0, 1e-5) << i;  // float32 rounding
    }
}

TEST(TofPulsedDirect, NoisyTotalsAreBinomialAroundTheExpectation) {
    // First-photon: a pixel's total is Binomial(N, P), P = total_expected / N.
    const std::string keys = R"("pde": 0.3, "dark_count_rate_hz": 1e6, "dead_time_s": 1e-6,
        "jitter_rms_s": 1e-10, "noise": )";
    const LoadedScene expected = load_scene(scene(spad(keys + "false"), kNirAmbient));
    const LoadedScene noisy = load_scene(scene(spad(keys + "true"), kNirAmbient));
    double sum_z = 0.0, sum_z2 = 0.0;
    int n = 0;
    for (int frame = 0; frame < 10; ++frame) {
        const sim::Frame e = std::move(capture(expected, frame)[0].frame);  // same path samples
        const sim::Frame f = std::move(capture(noisy, frame)[0].frame);
        for (std::size_t i = 0; i < f.pixel_count(); ++i) {
            const double mu = e.floats("spad.total_counts")[i];
            const double p = mu / 1000.0;
            const double z =
                (f.floats("spad.total_counts")[i] - mu) / std::sqrt(1000.0 * p * (1 - p));
            sum_z += z, sum_z2 += z * z;
            ++n;
        }
    }
    const double mean_z = sum_z / n, var_z = sum_z2 / n - mean_z * mean_z;
    std::printf("measured: SPAD totals mean z %.4f, variance ratio %.4f over %d\n", mean_z, var_z,
                n);
    EXPECT_LT(std::fabs(mean_z), 5.0 / std::sqrt(n));  // 5 standard errors
    EXPECT_NEAR(var_z, 1.0, 5.0 * std::sqrt(2.0 / n));
}

std::string exr_bytes(const sim::Frame& frame, const testing::ScratchDir& dir, const char* name) {
    sim::write_exr(frame, dir / name);
    return testing::read_file(dir / name);
}

TEST(TofPulsed, SameSeedGivesIdenticalBytesWithOneAndTwoThreads) {
    // Noise, fixed patterns and path tracing over the pixel footprint with two bounces.
    const std::string gated_text =
        scene(R"("mode": "gated", "repetitions": 500,
        "pixel": {"read_noise_e": 3, "prnu": 0.01, "dsnu_e": 2})",
              kNirAmbient, kPlane, R"({"samples_per_pixel": 3, "max_bounces": 2})");
    const std::string direct_text = scene(spad(R"("pde": 0.3, "dark_count_rate_hz": 1e6,
        "dead_time_s": 5e-9, "jitter_rms_s": 1e-10, "noise": true)"),
                                          kNirAmbient);
    testing::ScratchDir dir;
    for (const std::string& text : {gated_text, direct_text}) {
        const LoadedScene l = load_scene(text);
        std::vector<std::string> bytes[2];
        for (int threads : {1, 2}) {
            tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
            for (const SensorFrame& f : capture(l, 3)) {
                bytes[threads - 1].push_back(exr_bytes(f.frame, dir, "f.exr"));
            }
        }
        EXPECT_EQ(bytes[0], bytes[1]);
        EXPECT_FALSE(bytes[0].empty());
    }
}

// The message of loading a scene with the sensor block `sensor` (relative path).
std::string error_of(const std::string& sensor) {
    const std::string text =
        R"({"sensors": [{"name": "t", "type": "tof_pulsed", "width": 4, "height": 4,
        "intrinsics": {"fx": 4, "fy": 4, "cx": 1.5, "cy": 1.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}, )" +
        sensor + "}]}";
    testing::ScratchDir dir;
    const auto path = dir.write("scene.json", text);
    try {
        scenes::load_scene_file(path,
                                [](const sim::Params& block, std::size_t) { make_sensor(block); });
    } catch (const sim::ConfigError& e) {
        std::string message = e.what();
        const std::string prefix = path.string();
        if (message.rfind(prefix, 0) == 0) message = "scene.json" + message.substr(prefix.size());
        return message;
    }
    return "no error";
}

TEST(TofPulsedErrors, EveryRejectedParameterHasItsMessage) {
    const std::string p = "scene.json: /sensors/0/";
    EXPECT_EQ(error_of(R"("mode": "burst")"),
              p + "mode: must be one of \"gated\", \"direct\", got \"burst\"");
    EXPECT_EQ(error_of(R"("pulse_shape": "sawtooth")"),
              p + "pulse_shape: must be one of \"rectangular\", \"gaussian\", \"trapezoid\", got "
                  "\"sawtooth\"");
    EXPECT_EQ(error_of(R"("pulse_width_s": 0)"), p + "pulse_width_s: must be > 0, got 0");
    EXPECT_EQ(error_of(R"("pulse_width_s": -1e-9)"), p + "pulse_width_s: must be > 0, got -1e-09");
    EXPECT_EQ(
        error_of(R"("pulse_shape": "trapezoid", "pulse_width_s": 1e-8, "pulse_rise_s": 2e-8)"),
        p + "pulse_rise_s: must be in (0, 1e-08], got 2e-08");
    EXPECT_EQ(error_of(R"("pulse_rise_s": 1e-9)"),
              p + "pulse_rise_s: only allowed for pulse_shape \"trapezoid\"");
    EXPECT_EQ(error_of(R"("gates": 1)"), p + "gates: must be an integer in [2, 16], got 1");
    EXPECT_EQ(error_of(R"("gates": 17)"), p + "gates: must be an integer in [2, 16], got 17");
    EXPECT_EQ(error_of(R"("gate_width_s": 0)"), p + "gate_width_s: must be > 0, got 0");
    EXPECT_EQ(error_of(R"("gate_width_s": [1e-8, 1e-8, 1e-8])"),
              p + "gate_width_s: must be a number or a list of 2, got [1e-08,1e-08,1e-08]");
    EXPECT_EQ(error_of(R"("gate_delays_s": [0])"),
              p + "gate_delays_s: must be a list of 2 to 16 gate starts (s), got [0]");
    EXPECT_EQ(error_of(R"("gate_delays_s": [0, -1e-9])"),
              p + "gate_delays_s/1: must be >= 0, got -1e-09");
    EXPECT_EQ(error_of(R"("gate_delays_s": [0, 1e-8], "gates": 3)"),
              p + "gates: must equal the length of gate_delays_s (2), got 3");
    EXPECT_EQ(error_of(R"("background_width_s": -1)"),
              p + "background_width_s: must be > 0, got -1");
    EXPECT_EQ(error_of(R"("repetitions": 0)"),
              p + "repetitions: must be an integer in [1, 1000000000], got 0");
    EXPECT_EQ(error_of(R"("bins": 64)"), p + "bins: only allowed with \"mode\": \"direct\"");
    EXPECT_EQ(error_of(R"("repetition_period_s": 1e-8)"),
              p + "repetition_period_s: must be >= 6e-08, got 1e-08");
    EXPECT_EQ(error_of(R"("mode": "direct", "repetition_period_s": 1e-6)"),
              p + "repetition_period_s: only allowed with \"mode\": \"gated\"");
    EXPECT_EQ(error_of(R"("mode": "direct", "repetitions": 5)"),
              p + "repetitions: only allowed with \"mode\": \"gated\"");
    EXPECT_EQ(error_of(R"("mode": "direct", "bins": 0)"),
              p + "bins: must be an integer in [1, 16384], got 0");
    EXPECT_EQ(error_of(R"("mode": "direct", "bins": 20000)"),
              p + "bins: must be an integer in [1, 16384], got 20000");
    EXPECT_EQ(error_of(R"("mode": "direct", "bin_width_s": 0)"),
              p + "bin_width_s: must be > 0, got 0");
    EXPECT_EQ(error_of(R"("mode": "direct", "cycles": 0)"),
              p + "cycles: must be an integer in [1, 16777216], got 0");
    EXPECT_EQ(error_of(R"("mode": "direct", "bins": 100, "bin_width_s": 1e-9, "cycle_s": 5e-8)"),
              p + "cycle_s: must be >= 1e-07, got 5e-08");
    EXPECT_EQ(error_of(R"("mode": "direct", "spad": {"pde": 0})"),
              p + "spad/pde: must be in (0, 1], got 0");
    EXPECT_EQ(error_of(R"("mode": "direct", "spad": {"pde": 1.5})"),
              p + "spad/pde: must be in (0, 1], got 1.5");
    EXPECT_EQ(error_of(R"("mode": "direct", "spad": {"dark_count_rate_hz": -1})"),
              p + "spad/dark_count_rate_hz: must be >= 0, got -1");
    EXPECT_EQ(error_of(R"("mode": "direct", "spad": {"dead_time_s": -1e-9})"),
              p + "spad/dead_time_s: must be >= 0, got -1e-09");
    EXPECT_EQ(error_of(R"("mode": "direct", "spad": {"jitter_rms_s": -1})"),
              p + "spad/jitter_rms_s: must be >= 0, got -1");
    EXPECT_EQ(error_of(R"("mode": "direct", "pixel": {"quantum_efficiency": 0.5})"),
              p + "pixel/quantum_efficiency: unknown key, expected one of: fill_factor, pitch_m");
    // A pulsed emitter has no modulation phase.
    EXPECT_THAT(error_of(R"("emitter": {"modulation_phase_deg": 10})"),
                ::testing::HasSubstr(p + "emitter/modulation_phase_deg: unknown key"));
    EXPECT_THAT(error_of(R"("emitter": {"on_frames": {"every": 0}})"),
                ::testing::HasSubstr(p + "emitter/on_frames/every: must be an integer in [1, "));
}

TEST(TofPulsedErrors, TooManyHistogramValuesAreRejected) {
    const std::string text = R"({"sensors": [{"name": "t", "type": "tof_pulsed", "width": 4096,
        "height": 4096, "intrinsics": {"fx": 4, "fy": 4, "cx": 1.5, "cy": 1.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}, "mode": "direct", "bins": 16})";
    testing::ScratchDir dir;
    const auto path = dir.write("scene.json", text + "]}");
    try {
        scenes::load_scene_file(path,
                                [](const sim::Params& block, std::size_t) { make_sensor(block); });
        ADD_FAILURE() << "no error";
    } catch (const sim::ConfigError& e) {
        EXPECT_EQ(e.json_path(), "/sensors/0/bins");
        EXPECT_NE(std::string(e.what()).find(
                      "width x height x bins must be <= 2^27 (16777216 pixels), got 16"),
                  std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace depthsim::sensors
