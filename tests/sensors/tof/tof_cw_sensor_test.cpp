// The continuous-wave ToF sensor against closed forms: two returns add as phasors,
// a concave corner's multipath bias and its ground truth, the wiggling error of
// square-wave modulation from harmonic analysis, flying pixels at a depth edge,
// motion between sequential taps, ToF fixed-pattern noise, ambient light, the
// transient export, every rejected parameter, and determinism across thread counts.
// (Range decoding end to end, wrap-around, unwrapping and shot noise are tested with
// the estimator in tests/estimators/.)

#include "scenes/scene_file.h"
#include "sensors/registry.h"
#include "sensors/tof/correlation.h"
#include "sensors/tof/cw_correlation_sink.h"
#include "sim/error.h"
#include "sim/params.h"
#include "sim/scene.h"
#include "sim/simd.h"
#include "tests/support/scene_loading.h"
#include "tests/support/test_support.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <complex>
#include <cstdlib>
#include <cstring>
#include <numeric>

namespace depthsim::sensors {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = 3.14159265358979323846;

using testing::load_scene;
using testing::LoadedScene;

std::vector<SensorFrame> capture_all(const LoadedScene& l, std::int64_t frame = 0,
                                     double time_s = 0.0) {
    FrameRequest request;
    request.frame = frame;
    request.time_s = time_s;
    request.seed = 3;
    return l.sensors.at(0)->capture(*l.scene, request);
}

sim::Frame capture(const LoadedScene& l, std::int64_t frame = 0) {
    return std::move(capture_all(l, frame).front().frame);
}

// A tof_cw sensor block looking along +z from the origin: `w` x `h` pixels at focal
// length `f` px, a linear, noise-free pixel (1 DN per electron, 32-bit ADC, no full
// well in reach) so taps are expected electrons to 1 DN, plus `extra` keys.
std::string tof_sensor(int w, int h, double f, const std::string& extra) {
    return fmt::format(R"({{"name": "tof", "type": "tof_cw", "width": {}, "height": {},
        "intrinsics": {{"fx": {}, "fy": {}, "cx": {}, "cy": {}}},
        "pose": {{"position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, 1, 0]}},
        "pixel": {{"noise": false, "gain_dn_per_e": 1, "adc_bits": 32, "full_well_e": 1e12}},
        {}}})",
                       w, h, f, f, 0.5 * (w - 1), 0.5 * (h - 1), extra);
}

std::string scene_with(const std::string& objects, const std::string& sensor,
                       const std::string& lights = "") {
    return R"({"seed": 3, "objects": [)" + objects + "], " +
           (lights.empty() ? "" : R"("lights": [)" + lights + "], ") + R"("sensors": [)" + sensor +
           "]}";
}

std::string plane(double z, double width, double height, double x = 0.0,
                  const std::string& transform_extra = "", double albedo = 0.8) {
    return fmt::format(R"({{"shape": "plane", "size_m": [{}, {}],
        "transform": {{"translation_m": [{}, 0, {}]{}}},
        "material": {{"base_color": [{}, {}, {}], "roughness": 1}}}})",
                       width, height, x, z, transform_extra, albedo, albedo, albedo);
}

// The correlation samples of frequency `f` at pixel `i` as electrons.
std::vector<double> taps_e(const sim::Frame& frame, std::size_t f, std::size_t i) {
    const nlohmann::json& tof = frame.metadata().at("tof");
    const double black = tof.at("black_level_dn");
    const double gain = tof.at("gain_dn_per_e");
    const std::size_t n = tof.at("taps");
    std::vector<double> q(n);
    for (std::size_t k = 0; k < n; ++k) {
        q[k] = (frame.uints(fmt::format("tof.f{}.tap{}", f, k))[i] - black) / gain;
    }
    return q;
}

std::vector<double> tap_phases(const sim::Frame& frame) {
    std::vector<double> p;
    for (double d : frame.metadata().at("tof").at("tap_phase_deg")) p.push_back(d * kPi / 180.0);
    return p;
}

// First-harmonic phase of pixel `i` at frequency `f`, and optionally its amplitude.
double phase_at(const sim::Frame& frame, std::size_t f, std::size_t i,
                double* amplitude = nullptr) {
    const std::vector<double> q = taps_e(frame, f, i);
    const std::vector<double> theta = tap_phases(frame);
    return demodulate_phase(q.data(), theta.data(), q.size(), amplitude);
}

double wrap_pi(double x) { return x - 2.0 * kPi * std::round(x / (2.0 * kPi)); }

// The range a phase means at frequency f (co-located emitter, so range = path / 2).
double range_of_phase(double phase, double f) { return phase * kSpeedOfLight / (4.0 * kPi * f); }

TEST(CwTofSensor, TwoReturnsDecodeToThePhaseOfTheirPhasorSum) {
    // A near half-plane (x < 0, z = 1 m) and a far one (x > 0, z = 1.6 m) meet on the
    // optical axis, so the centre column's pixels see both: two returns, 0.6 m of
    // range apart. 80 MHz puts them 2 rad apart in phase, where the phasor sum's phase
    // is far from the amplitude-weighted mean of the two phases (checked below: the
    // test can tell the two apart). Direct light only, so each render of one
    // half-plane alone is one return per pixel.
    const std::string sensor =
        tof_sensor(15, 5, 400, R"("modulation_hz": 80e6, "emitter": {"power_w": 200},
        "render": {"max_bounces": 1, "samples_per_pixel": 64})");
    const std::string near = plane(1.0, 1.0, 1.0, -0.5);
    const std::string far = plane(1.6, 1.0, 1.0, 0.5, "", 0.5);
    const sim::Frame both = capture(load_scene(scene_with(near + "," + far, sensor)));
    const sim::Frame near_only = capture(load_scene(scene_with(near, sensor)));
    const sim::Frame far_only = capture(load_scene(scene_with(far, sensor)));
    const double f = 80e6;
    const std::size_t centre = 2 * 15 + 7;  // row 2, column 7: u = cx, straddles x = 0

    // Each alone: the phase of its range, 4 pi f z / c, to the footprint's spread
    // (the pixel spans 2.5 mrad: path differences below 1e-5 m, 3e-5 rad).
    double a_near = 0.0, a_far = 0.0;
    const double p_near = phase_at(near_only, 0, centre, &a_near);
    const double p_far = phase_at(far_only, 0, centre, &a_far);
    EXPECT_NEAR(wrap_pi(p_near - 4.0 * kPi * f * 1.0 / kSpeedOfLight), 0.0, 3e-5);
    EXPECT_NEAR(wrap_pi(p_far - 4.0 * kPi * f * 1.6 / kSpeedOfLight), 0.0, 3e-5);
    // DN rounding moves a phase by at most ~0.7 / A rad: the 3e-5 rad above needs A
    // above 2.5e4 e-, the 1e-4 rad below the combined amplitude above 1e4 e-.
    ASSERT_GT(a_near, 2.5e4);
    ASSERT_GT(a_far, 2.5e4);

    // Together: the phase of A_near e^{i phi_near} + A_far e^{i phi_far}. The taps are
    // sums of per-sample returns, rounded to whole electrons: |dphi| < sqrt(N/2) *
    // 0.5 e- / A ~ 1e-4 rad for A ~ 1e4 e-.
    const std::complex<double> sum = std::polar(a_near, p_near) + std::polar(a_far, p_far);
    const double expected = std::arg(sum);
    const double measured = phase_at(both, 0, centre);
    EXPECT_NEAR(wrap_pi(measured - expected), 0.0, 1e-4);
    const double weighted_mean = (a_near * p_near + a_far * p_far) / (a_near + a_far);
    EXPECT_GT(std::fabs(wrap_pi(weighted_mean - expected)), 0.05) << "phasor sum indistinct";
}

// Two walls at +-45 degrees meeting 2 m ahead on a vertical line: a concave corner.
std::string corner_scene(const std::string& render) {
    // A plane spans its local x; rotating about y by 135 (45) degrees points it along
    // (-1, 0, -1) / sqrt 2 ((1, 0, -1) / sqrt 2), so each wall runs 2 m from the
    // corner (0, 0, 2) back towards the camera.
    const double h = std::sqrt(0.5);
    const std::string left = fmt::format(
        R"({{"shape": "plane", "size_m": [2, 3], "transform": {{"translation_m": [{}, 0, {}],
            "rotation_deg": [0, 135, 0]}}, "material": {{"base_color": [0.9, 0.9, 0.9], "roughness": 1}}}})",
        -h, 2.0 - h);
    const std::string right = fmt::format(
        R"({{"shape": "plane", "size_m": [2, 3], "transform": {{"translation_m": [{}, 0, {}],
            "rotation_deg": [0, 45, 0]}}, "material": {{"base_color": [0.9, 0.9, 0.9], "roughness": 1}}}})",
        h, 2.0 - h);
    return scene_with(left + "," + right,
                      tof_sensor(24, 8, 24,
                                 R"("modulation_hz": 20e6, "emitter": {"power_w": 50},
        "render": {"pixel_filter": "point", "samples_per_pixel": 64, )" +
                                     render + "}"));
}

TEST(CwTofSensor, ConcaveCornerShowsAPositiveMultipathBiasThatItsGroundTruthReproduces) {
    // Light bouncing between the walls travels further than the direct path, so it
    // pulls the phase late: the decoded range is too long. With a point pixel filter
    // the direct returns of a pixel all have the length of tof.path_direct_m, so the
    // decoded range minus the true range is exactly the MPI error the sensor reports,
    // to the taps' rounding (A ~ 1e5 e-: ~1e-5 rad, ~1e-5 m at 20 MHz) and float
    // storage of the channels (1e-6 m).
    const sim::Frame frame =
        capture(load_scene(corner_scene(R"("max_bounces": 4, "russian_roulette": false)")));
    const auto range = frame.floats("range");
    const auto mpi = frame.floats("mpi.f0.error_m");
    const auto fraction = frame.floats("tof.direct_fraction");
    double mean_bias = 0.0;
    int pixels = 0, positive = 0;
    for (std::size_t i = 0; i < frame.pixel_count(); ++i) {
        if (!std::isfinite(range[i])) continue;
        const double decoded = range_of_phase(phase_at(frame, 0, i), 20e6);
        EXPECT_NEAR(decoded - range[i], mpi[i], 3e-5) << "pixel " << i;
        EXPECT_LT(fraction[i], 1.0f);
        mean_bias += mpi[i];
        positive += mpi[i] > 0.0f;
        ++pixels;
    }
    ASSERT_GT(pixels, 150);
    mean_bias /= pixels;
    // Every pixel is biased long; by centimetres for walls of albedo 0.9 at 2 m.
    EXPECT_EQ(positive, pixels);
    EXPECT_GT(mean_bias, 0.01);

    // Direct light only: no multipath, no error, the true range.
    const sim::Frame direct = capture(load_scene(corner_scene(R"("max_bounces": 1)")));
    const auto direct_range = direct.floats("range");
    const auto direct_mpi = direct.floats("mpi.f0.error_m");
    const auto direct_fraction = direct.floats("tof.direct_fraction");
    for (std::size_t i = 0; i < direct.pixel_count(); ++i) {
        if (!std::isfinite(direct_range[i])) continue;
        EXPECT_EQ(direct_mpi[i], 0.0f);
        EXPECT_EQ(direct_fraction[i], 1.0f);
        const double decoded = range_of_phase(phase_at(direct, 0, i), 20e6);
        EXPECT_NEAR(decoded, direct_range[i], 3e-5) << "pixel " << i;
    }
}

// A plane receding from about 1 m to about 4 m across the image (a floor seen from
// above at a slant): ranges that sweep several wiggling periods.
std::string slant_scene(const std::string& waveform) {
    return scene_with(plane(2.5, 3.0, 8.0, 0.0, R"(, "rotation_deg": [-70, 0, 0])"),
                      tof_sensor(8, 200, 120,
                                 R"("modulation_hz": 80e6, "waveform": ")" + waveform +
                                     R"(", "emitter": {"power_w": 4000},
        "render": {"pixel_filter": "point", "max_bounces": 1, "samples_per_pixel": 1})"));
}

// The phase error of 4-tap demodulation (taps at 0, 90, 180, 270 degrees) for the
// triangle correlation of square light and square demodulation, from its Fourier
// series C(x) = (8 / pi^2) sum_{n odd} cos(n x) / n^2: harmonic n lands in DFT bin 1
// as e^{+i n phi} when n = 1 mod 4 and as e^{-i n phi} when n = 3 mod 4, so the
// measured phasor is sum_n (1/n^2) e^{+-i n phi} and the error its argument minus phi.
double square_wave_wiggling(double phi) {
    std::complex<double> z = 0.0;
    for (int n = 1; n < 4001; n += 2) {
        const double sign = n % 4 == 1 ? 1.0 : -1.0;
        z += std::polar(1.0 / (double(n) * n), sign * n * phi);
    }
    return wrap_pi(std::arg(z) - phi);
}

TEST(CwTofSensor, SquareWaveModulationShowsTheWigglingErrorHarmonicAnalysisPredicts) {
    const sim::Frame square = capture(load_scene(slant_scene("square")));
    const sim::Frame sine = capture(load_scene(slant_scene("sine")));
    const auto path = square.floats("tof.path_direct_m");
    const double f = 80e6;
    double max_error = 0.0, max_sine_error = 0.0;
    int pixels = 0;
    for (std::size_t i = 0; i < square.pixel_count(); ++i) {
        if (!std::isfinite(path[i])) continue;
        ++pixels;
        const double truth = 2.0 * kPi * f * path[i] / kSpeedOfLight;
        const double error = wrap_pi(phase_at(square, 0, i) - truth);
        // The series at this pixel's phase, to the taps' rounding (A ~ 1e5 e-: 1e-5
        // rad) and the float path (4 m in float: 2.4e-7 m, 4e-7 rad).
        EXPECT_NEAR(error, square_wave_wiggling(truth), 5e-5) << "pixel " << i;
        max_error = std::max(max_error, std::fabs(error));
        max_sine_error = std::max(max_sine_error, std::fabs(wrap_pi(phase_at(sine, 0, i) - truth)));
    }
    ASSERT_GT(pixels, 1000);
    // Amplitude: the series' peak over a dense grid, reached within 1% by the image's
    // ~1600 pixels sampling ~6 periods (a period is c / (8 f) = 0.47 m of range). First
    // order, the error is -(1/9 - 1/25) sin 4 phi... summed: about 0.067 rad = 20 mm.
    double peak = 0.0;
    for (int s = 0; s < 20000; ++s)
        peak = std::max(peak, std::fabs(square_wave_wiggling(s * 1e-4 * kPi)));
    EXPECT_NEAR(max_error, peak, 0.01 * peak);
    EXPECT_GT(peak, 0.05);
    // (The series has period pi / 2 in phase, a quarter of the ambiguity range, and so
    // has the measured error: it matched at every pixel above.)
    // Sine modulation has no wiggling: only rounding remains.
    EXPECT_LT(max_sine_error, 5e-5);
}

TEST(CwTofSensor, FlyingPixelsAppearAtADepthEdgeWithValuesBetweenTheSurfaces) {
    // A near plane (z = 1 m) covers the left half of the view in front of a far one
    // (z = 2 m); pixels on the edge integrate both over their footprint (box filter)
    // and decode to a range in between: a flying pixel, from the physics alone.
    const LoadedScene l = load_scene(
        scene_with(plane(1.0, 2.0, 2.0, -1.0) + "," + plane(2.0, 6.0, 6.0),
                   tof_sensor(15, 4, 30, R"("modulation_hz": 20e6, "emitter": {"power_w": 50},
        "render": {"max_bounces": 1, "samples_per_pixel": 256}, "lens": {"f_number": 1.2})")));
    const sim::Frame frame = capture(l);
    int flying = 0;
    for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 15; ++i) {
            const std::size_t p = static_cast<std::size_t>(j) * 15 + i;
            const double decoded = range_of_phase(phase_at(frame, 0, p), 20e6);
            const double truth = frame.floats("range")[p];
            if (i == 7) {
                // Straddles x = 0 (u = cx = 7): strictly between the surfaces' ranges.
                EXPECT_GT(decoded, 1.0) << i;
                EXPECT_LT(decoded, 2.0 * 1.01) << i;
                flying += std::fabs(decoded - truth) > 0.05;
            } else if (i <= 5 || i >= 9) {
                // A whole footprint on one surface: its range (to the footprint's spread).
                EXPECT_NEAR(decoded, truth, 2e-3) << i;
            }
        }
    }
    EXPECT_EQ(flying, 4) << "the edge pixels should fly";
}

TEST(CwTofSensor, SequentialTapsOfAMovingSensorAreEachTracedAtTheirOwnTime) {
    // One tap per exposure (1 ms each plus 0.5 ms readout) while the sensor moves
    // back at 2 m/s: tap k is what a still sensor sees at the middle of exposure k,
    // t_k = 1.5 ms k + 0.5 ms, 3 mm further back each time.
    const std::string render =
        R"("render": {"pixel_filter": "point", "max_bounces": 1, "samples_per_pixel": 1})";
    const std::string moving = tof_sensor(8, 6, 8,
                                          R"("tap_sequence": "sequential", "exposure_s": 1e-3,
        "readout_s": 5e-4, "motion": {"velocity_m_s": [0, 0, -2]}, )" +
                                              render);
    const sim::Frame frame = capture(load_scene(scene_with(plane(1.5, 4.0, 4.0), moving)));
    for (int k = 0; k < 4; ++k) {
        const double t = 1.5e-3 * k + 0.5e-3;
        std::string still = tof_sensor(8, 6, 8, R"("tap_sequence": "sequential", )" + render);
        still.replace(still.find("\"position_m\": [0, 0, 0]"), 23,
                      fmt::format("\"position_m\": [0, 0, {}]", -2.0 * t));
        still.replace(still.find("\"look_at_m\": [0, 0, 1]"), 22,
                      fmt::format("\"look_at_m\": [0, 0, {}]", 1.0 - 2.0 * t));
        const sim::Frame reference = capture(load_scene(scene_with(plane(1.5, 4.0, 4.0), still)));
        const auto a = frame.uints(fmt::format("tof.f0.tap{}", k));
        const auto b = reference.uints(fmt::format("tof.f0.tap{}", k));
        for (std::size_t i = 0; i < a.size(); ++i) {
            // Equal to a DN's rounding (the poses differ in the last bits).
            EXPECT_NEAR(double(a[i]), double(b[i]), 1.0) << "tap " << k << " pixel " << i;
        }
    }
    // ...and the motion is visible: the plane recedes 9 mm between tap 0 and tap 3
    // (4.5 ms at 2 m/s), a phase change of 4 pi f dz / c = 0.0075 rad at 20 MHz, so the
    // moving sensor's last tap differs from a still sensor's by more than rounding.
    const sim::Frame still = capture(load_scene(scene_with(
        plane(1.5, 4.0, 4.0), tof_sensor(8, 6, 8, R"("tap_sequence": "sequential", )" + render))));
    int differing = 0;
    for (std::size_t i = 0; i < still.pixel_count(); ++i) {
        differing += still.uints("tof.f0.tap3")[i] != frame.uints("tof.f0.tap3")[i];
    }
    EXPECT_GT(differing, 40);
}

TEST(CwTofSensor, SequentialTapsOfAMovingSceneAreEachTracedAtTheirOwnTime) {
    // As above with the sensor still and the plane receding at 2 m/s: tap k is what the
    // sensor sees of a still plane 2 t_k metres further away.
    const std::string render =
        R"("render": {"pixel_filter": "point", "max_bounces": 1, "samples_per_pixel": 1})";
    const std::string sensor = tof_sensor(8, 6, 8,
                                          R"("tap_sequence": "sequential", "exposure_s": 1e-3,
        "readout_s": 5e-4, )" + render);
    const std::string receding = R"({"shape": "plane", "size_m": [4, 4],
        "transform": {"translation_m": [0, 0, 1.5]}, "motion": {"velocity_m_s": [0, 0, 2]},
        "material": {"base_color": [0.8, 0.8, 0.8], "roughness": 1}})";
    const LoadedScene moving = load_scene(scene_with(receding, sensor));
    const sim::Frame frame = capture(moving);
    for (int k = 0; k < 4; ++k) {
        const double t = 1.5e-3 * k + 0.5e-3;
        const sim::Frame reference =
            capture(load_scene(scene_with(plane(1.5 + 2.0 * t, 4.0, 4.0), sensor)));
        const auto a = frame.uints(fmt::format("tof.f0.tap{}", k));
        const auto b = reference.uints(fmt::format("tof.f0.tap{}", k));
        for (std::size_t i = 0; i < a.size(); ++i) {
            // Equal to a DN's rounding (the plane's transforms differ in the last bits).
            EXPECT_NEAR(double(a[i]), double(b[i]), 1.0) << "tap " << k << " pixel " << i;
        }
    }
    // The receding plane is seen: its last tap differs from a still plane's.
    const sim::Frame still = capture(load_scene(scene_with(plane(1.5, 4.0, 4.0), sensor)));
    int differing = 0;
    for (std::size_t i = 0; i < still.pixel_count(); ++i) {
        differing += still.uints("tof.f0.tap3")[i] != frame.uints("tof.f0.tap3")[i];
    }
    EXPECT_GT(differing, 40);
}

TEST(CwTofSensor, GroundTruthIsOfTheMiddleOfTheFramesExposures) {
    // Four sequential 1 ms exposures with 0.5 ms readouts span [0, 5.5 ms]: the sidecar's time
    // block says so, and the ground truth shows the receding plane at 2.75 ms, 1.5055 m.
    const std::string sensor =
        tof_sensor(8, 6, 8, R"("tap_sequence": "sequential", "exposure_s": 1e-3,
        "readout_s": 5e-4, "render": {"max_bounces": 1, "samples_per_pixel": 1})");
    const std::string receding = R"({"shape": "plane", "size_m": [4, 4],
        "transform": {"translation_m": [0, 0, 1.5]}, "motion": {"velocity_m_s": [0, 0, 2]}})";
    const sim::Frame frame = capture(load_scene(scene_with(receding, sensor)));
    const nlohmann::json& time = frame.metadata().at("time");
    EXPECT_DOUBLE_EQ(time.at("exposure_start_s").get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(time.at("exposure_end_s").get<double>(), 5.5e-3);
    EXPECT_DOUBLE_EQ(time.at("exposure_mid_s").get<double>(), 2.75e-3);
    // Z in float: 1.5055 to 1.2e-7.
    EXPECT_NEAR(frame.floats("Z")[3 * 8 + 4], 1.5 + 2.0 * 2.75e-3, 2e-7);
}

TEST(CwTofSensor, PhaseOffsetAndTapMismatchFixedPatternsHaveTheirStatistics) {
    const std::string render = R"("modulation_hz": 20e6, "emitter": {"power_w": 50},
        "render": {"pixel_filter": "point", "max_bounces": 1, "samples_per_pixel": 1})";
    const std::string objects = plane(2.0, 10.0, 10.0);
    const sim::Frame clean =
        capture(load_scene(scene_with(objects, tof_sensor(40, 30, 40, render))));
    // Per-pixel phase offset alone: the decoded phase moves by it.
    const sim::Frame phase_only = capture(load_scene(scene_with(
        objects, tof_sensor(40, 30, 40, render + R"(, "fpn": {"phase_offset_deg": 2})"))));
    std::vector<double> d;
    for (std::size_t i = 0; i < clean.pixel_count(); ++i) {
        d.push_back(wrap_pi(phase_at(phase_only, 0, i) - phase_at(clean, 0, i)));
    }
    const double mean = std::accumulate(d.begin(), d.end(), 0.0) / d.size();
    double var = 0.0;
    for (double x : d) var += (x - mean) * (x - mean);
    const double sigma = std::sqrt(var / (d.size() - 1));
    // 1200 pixels: the sample std's relative standard error is 1 / sqrt(2 n) = 2%, so
    // 8% is 4 of them.
    EXPECT_NEAR(sigma, 2.0 * kPi / 180.0, 0.08 * 2.0 * kPi / 180.0);

    // Gain mismatch alone: the ratio of a tap to its clean value; offset mismatch
    // alone: the difference, in electrons.
    const sim::Frame gain_only = capture(load_scene(scene_with(
        objects, tof_sensor(40, 30, 40, render + R"(, "fpn": {"tap_gain_mismatch": 0.01})"))));
    const sim::Frame offset_only = capture(load_scene(scene_with(
        objects, tof_sensor(40, 30, 40, render + R"(, "fpn": {"tap_offset_mismatch_e": 30})"))));
    std::vector<double> ratio, offset;
    for (std::size_t k = 0; k < 4; ++k) {
        const auto a = gain_only.uints(fmt::format("tof.f0.tap{}", k));
        const auto o = offset_only.uints(fmt::format("tof.f0.tap{}", k));
        const auto b = clean.uints(fmt::format("tof.f0.tap{}", k));
        for (std::size_t i = 0; i < a.size(); ++i) {
            ratio.push_back(double(a[i]) / b[i]);
            offset.push_back(double(o[i]) - double(b[i]));
        }
    }
    const auto stats = [](const std::vector<double>& x) {
        const double m = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
        double v = 0.0;
        for (double e : x) v += (e - m) * (e - m);
        return std::pair(m, std::sqrt(v / (x.size() - 1)));
    };
    // 4800 samples: the std's standard error is 1%, so 5% is 5 of them; the taps'
    // rounding (1 e- on ~1e4 e-, and 1 e- on 30 e-) is negligible against both.
    const auto [rmean, rstd] = stats(ratio);
    EXPECT_NEAR(rstd, 0.01, 0.05 * 0.01);
    const auto [omean, ostd] = stats(offset);
    EXPECT_NEAR(ostd, 30.0, 0.05 * 30.0);
    EXPECT_NEAR(omean, 0.0, 2.0);  // 5 standard errors of the mean (30 / sqrt 4800)
    EXPECT_NEAR(rmean, 1.0, 0.001);
    // A fixed pattern: the same phase offsets in another frame (whose pixel and
    // aperture samples differ, but equally for every tap, so the phase keeps only the
    // taps' rounding, ~1e-4 rad); others for another serial number.
    const auto offsets = [&](const std::string& fpn_block, std::int64_t index) {
        const sim::Frame c =
            capture(load_scene(scene_with(objects, tof_sensor(40, 30, 40, render))), index);
        const sim::Frame p = capture(
            load_scene(scene_with(objects, tof_sensor(40, 30, 40, render + fpn_block))), index);
        std::vector<double> out;
        for (std::size_t i = 0; i < c.pixel_count(); ++i) {
            out.push_back(wrap_pi(phase_at(p, 0, i) - phase_at(c, 0, i)));
        }
        return out;
    };
    const std::string serial1 = R"(, "fpn": {"phase_offset_deg": 2})";
    const std::vector<double> frame5 = offsets(serial1, 5);
    std::string other_serial =
        tof_sensor(40, 30, 40, render + R"(, "fpn": {"phase_offset_deg": 2})");
    other_serial.replace(other_serial.find("\"full_well_e\": 1e12"), 19,
                         "\"full_well_e\": 1e12, \"serial_number\": 2");
    const sim::Frame o = capture(load_scene(scene_with(objects, other_serial)));
    int same = 0, different = 0;
    for (std::size_t i = 0; i < d.size(); ++i) {
        same += std::fabs(frame5[i] - d[i]) < 2e-4;
        different += std::fabs(wrap_pi(phase_at(o, 0, i) - phase_at(clean, 0, i)) - d[i]) > 1e-2;
    }
    EXPECT_EQ(same, static_cast<int>(d.size()));
    EXPECT_GT(different, static_cast<int>(d.size()) / 2);
}

TEST(CwTofSensor, AmbientLightInTheBandRaisesEveryTapAlikeAndOtherBandsAreFiltered) {
    const std::string sensor =
        tof_sensor(8, 6, 8, R"("modulation_hz": 20e6, "emitter": {"power_w": 50},
        "render": {"pixel_filter": "point", "max_bounces": 1, "samples_per_pixel": 1})");
    const std::string objects = plane(2.0, 10.0, 10.0);
    const sim::Frame dark = capture(load_scene(scene_with(objects, sensor)));
    const sim::Frame nir_sun = capture(load_scene(scene_with(
        objects, sensor,
        R"({"type": "directional", "direction": [0, 0, 1], "irradiance_w_m2": 20, "band": "nir"})")));
    const sim::Frame red_sun = capture(load_scene(scene_with(
        objects, sensor,
        R"({"type": "directional", "direction": [0, 0, 1], "irradiance_w_m2": 20, "color": [1, 0, 0]})")));
    for (std::size_t i = 0; i < dark.pixel_count(); ++i) {
        const std::vector<double> q0 = taps_e(dark, 0, i), q1 = taps_e(nir_sun, 0, i),
                                  q2 = taps_e(red_sun, 0, i);
        // Ambient adds the same charge to every tap (to 1 e- of rounding each)...
        const double added = q1[0] - q0[0];
        EXPECT_GT(added, 1000.0);
        for (std::size_t k = 0; k < 4; ++k) {
            EXPECT_NEAR(q1[k] - q0[k], added, 2.0);
            EXPECT_EQ(q2[k], q0[k]) << "the band-pass filter passes NIR only";
        }
        // ...so the phase stays (rounding: 2 e- over A ~ 1e4 e-).
        EXPECT_NEAR(wrap_pi(phase_at(nir_sun, 0, i) - phase_at(dark, 0, i)), 0.0, 1e-3);
    }
}

TEST(CwTofSensor, TransientExportBinsTheReturnsByPathLength) {
    // A plane at 1.51 m: the central pixels' direct path is 3.02 m, in bin 60 of 5 cm
    // bins; the bins of a pixel sum to its whole own-light signal D, which the taps
    // also give: sum_k q_k = N T D / 2 for evenly spaced taps (the correlation sums to
    // zero over them) and no ambient.
    const LoadedScene l = load_scene(scene_with(
        plane(1.51, 10.0, 10.0),
        tof_sensor(8, 6, 200,
                   R"("modulation_hz": 20e6, "exposure_s": 1e-3, "emitter": {"power_w": 50},
        "transient": {"bins": 100, "bin_width_m": 0.05},
        "render": {"max_bounces": 1, "samples_per_pixel": 16})")));
    const std::vector<SensorFrame> frames = capture_all(l);
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[1].suffix, "_transient");
    const sim::Frame& t = frames[1].frame;
    const std::size_t centre = 3 * 8 + 4;
    int peak = 0;
    double total = 0.0, best = -1.0;
    for (int b = 0; b < 100; ++b) {
        const double v = t.floats(fmt::format("transient.b{:04d}", b))[centre];
        total += v;
        if (v > best) best = v, peak = b;
    }
    EXPECT_EQ(peak, 60);
    const std::vector<double> q = taps_e(frames[0].frame, 0, centre);
    const double d = 2.0 * std::accumulate(q.begin(), q.end(), 0.0) / (4 * 1e-3);
    // Float bins and whole-electron taps (~1e4 e-): 1e-3 relative.
    EXPECT_NEAR(total, d, 1e-3 * d);
}

TEST(CwTofSensor, TwoAndThreeTapPixelsAndCustomTapPhasesDecodeTheRange) {
    for (const std::string taps :
         {R"("taps": 2)", R"("taps": 3)", R"("taps": 3, "tap_phase_deg": [10, 100, 250])"}) {
        const sim::Frame frame = capture(load_scene(scene_with(
            plane(2.0, 10.0, 10.0),
            tof_sensor(8, 6, 8, taps + R"(, "modulation_hz": 20e6, "emitter": {"power_w": 50},
            "render": {"pixel_filter": "point", "max_bounces": 1, "samples_per_pixel": 1})"))));
        const auto range = frame.floats("range");
        for (std::size_t i = 0; i < frame.pixel_count(); ++i) {
            // Taps of ~1e4 e- rounded to 1 e-: ~1e-4 rad, 0.1 mm at 20 MHz.
            EXPECT_NEAR(range_of_phase(phase_at(frame, 0, i), 20e6), range[i], 2e-4) << taps;
        }
        if (taps == R"("taps": 2)") {
            // Two storage nodes: two exposures of complementary pairs.
            EXPECT_EQ(frame.metadata()["tof"]["subframes"].size(), 2u);
            EXPECT_EQ(frame.metadata()["tof"]["taps"], 4);
        }
    }
}

// With several bounces (trace_path) and with direct light only (the Embree packets of
// sim/direct_light.h).
TEST(CwTofSensor, SameSeedGivesIdenticalTapsWhateverTheThreadCount) {
    for (const int bounces : {3, 1}) {
        const LoadedScene l = load_scene(
            scene_with(plane(1.0, 2.0, 2.0, -1.0) + "," + plane(2.0, 6.0, 6.0),
                       fmt::format(R"({{"name": "tof", "type": "tof_cw", "width": 40, "height": 30,
            "intrinsics": {{"fx": 40, "fy": 40, "cx": 19.5, "cy": 14.5}},
            "pose": {{"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}},
            "modulation_hz": [80e6, 16e6], "fpn": {{"phase_offset_deg": 1, "tap_gain_mismatch": 0.01}},
            "pixel": {{"read_noise_e": 5, "dark_current_e_s": 100}},
            "transient": {{"bins": 8, "bin_width_m": 1}},
            "render": {{"max_bounces": {}, "samples_per_pixel": 4}}}})",
                                   bounces)));
        const auto run = [&](int threads) {
            tbb::task_arena arena(threads);
            std::vector<SensorFrame> frames;
            arena.execute([&] { frames = capture_all(l, 2); });
            return frames;
        };
        const std::vector<SensorFrame> one = run(1), two = run(2);
        ASSERT_EQ(one.size(), two.size());
        for (std::size_t f = 0; f < one.size(); ++f) {
            ASSERT_EQ(one[f].frame.channels().size(), two[f].frame.channels().size());
            for (std::size_t c = 0; c < one[f].frame.channels().size(); ++c) {
                const sim::Channel& a = one[f].frame.channels()[c];
                const sim::Channel& b = two[f].frame.channels()[c];
                EXPECT_EQ(a.name, b.name);
                EXPECT_TRUE(a.data == b.data) << a.name << ", " << bounces << " bounces";
            }
        }
        // A second capture by the same sensor (its buffers kept from the first) is the same.
        EXPECT_TRUE(capture_all(l, 2)[0].frame.channels()[0].data ==
                    one[0].frame.channels()[0].data);
        // Noise is on: another frame index draws other noise.
        const std::vector<SensorFrame> other = capture_all(l, 3);
        EXPECT_FALSE(other[0].frame.channels()[0].data == one[0].frame.channels()[0].data);
    }
}

// The noise and pixel model run in SIMD lanes at the level DEPTHSIM_SIMD names (or the best
// the CPU runs): every level gives the same bytes.
TEST(CwTofSensor, EverySimdLevelGivesTheSameBytes) {
    const LoadedScene l =
        load_scene(scene_with(plane(1.0, 2.0, 2.0, -1.0) + "," + plane(2.0, 6.0, 6.0),
                              R"({"name": "tof", "type": "tof_cw", "width": 37, "height": 23,
            "intrinsics": {"fx": 30, "fy": 30, "cx": 18, "cy": 11},
            "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
            "modulation_hz": [80e6, 16e6], "exposure_s": 1e-4, "emitter": {"power_w": 0.6},
            "fpn": {"phase_offset_deg": 1, "tap_gain_mismatch": 0.01, "tap_offset_mismatch_e": 2},
            "pixel": {"read_noise_e": 5, "dark_current_e_s": 100, "prnu": 0.01, "dsnu_e": 1},
            "render": {"max_bounces": 1, "samples_per_pixel": 2}})"));
    const char* before = std::getenv("DEPTHSIM_SIMD");
    const std::string saved = before != nullptr ? before : "";
    std::vector<std::vector<SensorFrame>> frames;
    for (sim::SimdLevel level : sim::supported_simd_levels()) {
        ::setenv("DEPTHSIM_SIMD", sim::to_string(level).c_str(), 1);
        frames.push_back(capture_all(l));
    }
    if (before != nullptr) {
        ::setenv("DEPTHSIM_SIMD", saved.c_str(), 1);
    } else {
        ::unsetenv("DEPTHSIM_SIMD");
    }
    for (std::size_t k = 1; k < frames.size(); ++k) {
        const auto& a = frames[0][0].frame.channels();
        const auto& b = frames[k][0].frame.channels();
        ASSERT_EQ(a.size(), b.size());
        for (std::size_t c = 0; c < a.size(); ++c) {
            EXPECT_TRUE(a[c].data == b[c].data) << a[c].name << " at level " << k;
        }
    }
    // The taps span both Poisson regimes (exact below 32 e-, approximated above), so every
    // path of the kernel is compared.
    const auto tap = frames[0][0].frame.uints("tof.f0.tap0");
    const auto [lo, hi] = std::minmax_element(tap.begin(), tap.end());
    const double gain = frames[0][0].frame.metadata()["tof"]["gain_dn_per_e"];
    EXPECT_LT(*lo / gain, 32.0);
    EXPECT_GT(*hi / gain, 100.0);
}

std::string sensor_error(const std::string& extra) {
    try {
        const auto s = make_sensor(
            sim::Params::root(nlohmann::json::parse(
                                  R"({"name": "t", "type": "tof_cw", "width": 8, "height": 6,
                "intrinsics": {"fx": 8, "fy": 8, "cx": 3.5, "cy": 2.5},
                "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}, )" +
                                  extra + "}"),
                              "s.json"));
    } catch (const sim::ConfigError& e) {
        return e.what();
    }
    return "(accepted)";
}

TEST(CwTofSensor, RejectsEveryBadParameterWithItsPathAndExpectation) {
    EXPECT_THAT(sensor_error(R"("taps": 5)"),
                HasSubstr("s.json: /taps: must be an integer in [2, 4], got 5"));
    EXPECT_THAT(sensor_error(R"("modulation_hz": -2e7)"),
                HasSubstr("s.json: /modulation_hz: must be"));
    EXPECT_THAT(sensor_error(R"("modulation_hz": [])"),
                HasSubstr("/modulation_hz: must be a number or a non-empty list"));
    EXPECT_THAT(sensor_error(R"("modulation_hz": [8e7, 2e7], "exposure_s": [1e-3])"),
                HasSubstr("/exposure_s: must be a number or a list of 2"));
    EXPECT_THAT(sensor_error(R"("exposure_s": 0)"), HasSubstr("/exposure_s: must be > 0, got 0"));
    EXPECT_THAT(sensor_error(R"("waveform": "sawtooth")"), HasSubstr("/waveform: must be one of"));
    EXPECT_THAT(sensor_error(R"("waveform": "table", "correlation": [1, 0, -1])"),
                HasSubstr("/correlation: must be a list of at least 8 samples"));
    EXPECT_THAT(sensor_error(R"("waveform": "table", "correlation": [1, 1, 1, 1, 1, 1, 1, 1])"),
                HasSubstr("/correlation: must not be constant"));
    EXPECT_THAT(sensor_error(R"("waveform": "trapezoid", "rise_fraction": 0)"),
                HasSubstr("/rise_fraction: must be"));
    EXPECT_THAT(sensor_error(R"("modulation_contrast": 0)"),
                HasSubstr("/modulation_contrast: must be"));
    EXPECT_THAT(sensor_error(R"("modulation_contrast": 1.5)"),
                HasSubstr("/modulation_contrast: must be"));
    EXPECT_THAT(sensor_error(R"("tap_phase_deg": [0, 90])"), HasSubstr("/tap_phase_deg"));
    EXPECT_THAT(
        sensor_error(R"("taps": 4, "tap_phase_deg": [0, 360, 90, 720])"),
        HasSubstr("s.json: /tap_phase_deg: must hold at least 3 phases distinct modulo 360, got "
                  "[0,360,90,720]"));
    EXPECT_THAT(sensor_error(R"("tap_sequence": "random")"),
                HasSubstr("/tap_sequence: must be one of"));
    EXPECT_THAT(sensor_error(R"("readout_s": -1)"), HasSubstr("/readout_s: must be >= 0, got -1"));
    EXPECT_THAT(sensor_error(R"("fpn": {"tap_gain_mismatch": 2})"),
                HasSubstr("/fpn/tap_gain_mismatch: must be"));
    EXPECT_THAT(sensor_error(R"("fpn": {"phase_offset_deg": -1})"),
                HasSubstr("/fpn/phase_offset_deg: must be >= 0"));
    EXPECT_THAT(sensor_error(R"("fpn": {"gain": 1})"), HasSubstr("/fpn/gain"));
    EXPECT_THAT(sensor_error(R"("transient": {"bins": 0, "bin_width_m": 0.1})"),
                HasSubstr("/transient/bins: must be"));
    EXPECT_THAT(sensor_error(R"("transient": {"bins": 10})"), HasSubstr("/transient/bin_width_m"));
    EXPECT_THAT(sensor_error(R"("emitter": {"power_w": 0})"),
                HasSubstr("/emitter/power_w: must be > 0, got 0"));
    EXPECT_THAT(sensor_error(R"("emitter": {"wavelength_nm": 500})"),
                HasSubstr("/emitter/wavelength_nm: must be"));
    EXPECT_THAT(sensor_error(R"("emitter": {"fov_deg": 60, "profile": {"type": "cosine"}})"),
                HasSubstr("/emitter/fov_deg: give either fov_deg or profile, not both"));
    EXPECT_THAT(sensor_error(R"("render": {"samples_per_pixel": 0})"),
                HasSubstr("/render/samples_per_pixel: must be"));
    EXPECT_THAT(sensor_error(R"("motion": {"velocity": [0, 0, 1]})"),
                HasSubstr("/motion/velocity"));
    EXPECT_THAT(sensor_error(R"("emitter": {"on_frames": {"every": 0}})"),
                HasSubstr("/emitter/on_frames/every: must be an integer in [1, "));
    EXPECT_THAT(sensor_error(R"("emitter": {"on_frames": {"first": -1}})"),
                HasSubstr("/emitter/on_frames/first: must be an integer in [0, "));
    EXPECT_THAT(sensor_error(R"("emitter": {"on_frames": {"odd": true}})"),
                HasSubstr("/emitter/on_frames/odd: unknown key"));
    EXPECT_THAT(sensor_error(R"("emitter": {"modulation_phase_deg": 400})"),
                HasSubstr("/emitter/modulation_phase_deg: must be in [-360, 360], got 400"));
    EXPECT_THAT(sensor_error(R"("emitter": {"seen_by_other_sensors": 1})"),
                HasSubstr("/emitter/seen_by_other_sensors"));
    EXPECT_THAT(sensor_error(R"("frequency": 2e7)"), HasSubstr("/frequency"));
    EXPECT_EQ(
        sensor_error(R"("modulation_hz": [80e6, 16e6, 120e6], "exposure_s": [1e-3, 2e-3, 1e-3])"),
        "(accepted)");
}

}  // namespace
}  // namespace depthsim::sensors
