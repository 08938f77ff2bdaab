// Two CW ToF cameras facing one wall see each other's light (sensors/emission.h): at the
// same frequency the other camera's return adds to a camera's own as a phasor, at the phase
// of its path emitter A -> wall -> camera B and the two modulations' phase difference, so
// the range bias is the one the phasor sum predicts; at another frequency it adds its DC
// part and no bias beyond the beat's residue over the exposure; on alternate frames
// (on_frames) neither sees the other; and a camera's NIR channel sees a ToF emitter in
// proportion to the part of its exposure the emitter is on.

#include "sensors/emission.h"
#include "sensors/tof/cw_correlation_sink.h"
#include "sim/scene.h"
#include "tests/support/scene_loading.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

namespace depthsim::sensors {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kWidth = 9, kHeight = 5;
constexpr std::size_t kCentre = 2 * kWidth + 4;
constexpr double kWall = 2.0;  // m

// A 9 x 5 tof_cw camera at `x_m` looking along +z, a linear noise-free pixel (1 DN per
// electron, 32-bit ADC), direct light only, at `hz`, with `emitter` keys.
std::string tof(const char* name, double x_m, double hz, const std::string& emitter,
                const std::string& extra = "") {
    return fmt::format(R"({{"name": "{}", "type": "tof_cw", "width": 9, "height": 5,
        "intrinsics": {{"fx": 200, "fy": 200, "cx": 4, "cy": 2}},
        "pose": {{"position_m": [{}, 0, 0], "look_at_m": [{}, 0, 1], "up": [0, 1, 0]}},
        "pixel": {{"noise": false, "gain_dn_per_e": 1, "adc_bits": 32, "full_well_e": 1e12}},
        "modulation_hz": {}, "render": {{"max_bounces": 1, "samples_per_pixel": 16}},
        "emitter": {{"power_w": 400{}}}{}}})",
                       name, x_m, x_m, hz, emitter, extra);
}

std::string scene(
    const std::string& sensors,
    const std::string& material = R"({"base_color": [0.8, 0.8, 0.8], "roughness": 1})") {
    return R"({"seed": 3, "objects": [{"shape": "plane", "size_m": [20, 20],
        "transform": {"translation_m": [0, 0, 2]}, "material": )" +
           material + R"(}], "sensors": [)" + sensors + "]}";
}

// Sensor `s`'s frame `frame`, seeing the others (or not).
sim::Frame capture(const testing::LoadedScene& l, std::size_t s, std::int64_t frame = 0,
                   bool see_others = true) {
    const EmissionSet set = gather_emissions(l.sensors, 30.0, l.seed);
    FrameRequest request;
    request.frame = frame;
    request.time_s = frame / 30.0;
    request.seed = 3;
    request.sensor_index = static_cast<std::uint32_t>(s);
    request.emissions = see_others ? &set : nullptr;
    return std::move(l.sensors.at(s)->capture(*l.scene, request).front().frame);
}

// The taps of pixel i as electrons less their mean, as a phasor (first harmonic) at the
// default tap phases 0, 90, 180, 270 degrees, and the taps' mean.
struct Taps {
    std::complex<double> phasor;
    double mean = 0.0;
};
Taps taps(const sim::Frame& frame, std::size_t i) {
    const nlohmann::json& t = frame.metadata().at("tof");
    const double black = t.at("black_level_dn");
    double q[4], theta[4];
    Taps out;
    for (int k = 0; k < 4; ++k) {
        q[k] = frame.uints(fmt::format("tof.f0.tap{}", k))[i] - black;
        theta[k] = k * kPi / 2;
        out.mean += 0.25 * q[k];
    }
    double amplitude = 0.0;
    const double phase = demodulate_phase(q, theta, 4, &amplitude);
    out.phasor = std::polar(amplitude, phase);
    return out;
}

double wrap_pi(double x) { return x - 2.0 * kPi * std::round(x / (2.0 * kPi)); }

// The optical path of the centre pixel of camera B (at the origin) for light of an emitter
// at (x, 0, 0): to the wall point on B's axis and back to B.
double path_from(double x) { return std::hypot(x, kWall) + kWall; }

TEST(TofInterference, SameFrequencyAddsTheOtherCamerasReturnAsAPhasor) {
    const double hz = 20e6;
    const std::string b = tof("b", 0.0, hz, "");
    const std::string a = tof("a", 0.3, hz, R"(, "modulation_phase_deg": 40)");
    const testing::LoadedScene both = testing::load_scene(scene(b + "," + a));
    // B alone; A's light alone in B (B's own emitter off on frame 0).
    const testing::LoadedScene alone = testing::load_scene(scene(b));
    const testing::LoadedScene a_only = testing::load_scene(
        scene(tof("b", 0.0, hz, R"(, "on_frames": {"every": 2, "first": 1})") + "," + a));
    const Taps own = taps(capture(alone, 0), kCentre);
    const Taps other = taps(capture(a_only, 0), kCentre);
    const Taps sum = taps(capture(both, 0), kCentre);

    // Each return at the phase of its path, A's shifted by the modulations' difference
    // (A leads by 40 degrees: its light looks 40 degrees nearer). The pixel's footprint
    // spreads paths by < 1e-5 m (4e-6 rad); DN rounding moves a phase by ~1/A rad.
    ASSERT_GT(std::abs(own.phasor), 1e5);
    ASSERT_GT(std::abs(other.phasor), 1e5);
    const double k = 2 * kPi * hz / sim::kSpeedOfLight;
    EXPECT_NEAR(wrap_pi(std::arg(own.phasor) - k * path_from(0.0)), 0.0, 2e-5);
    EXPECT_NEAR(wrap_pi(std::arg(other.phasor) - (k * path_from(0.3) - kPi * 40 / 180)), 0.0, 2e-5);
    // Together: the phasor sum, and the DC parts add.
    const std::complex<double> predicted = own.phasor + other.phasor;
    EXPECT_NEAR(wrap_pi(std::arg(sum.phasor) - std::arg(predicted)), 0.0, 2e-5);
    EXPECT_NEAR(std::abs(sum.phasor) / std::abs(predicted), 1.0, 1e-5);
    // Each tap is rounded to 1 DN (1 e-): the three means agree to 1.5 e-.
    EXPECT_NEAR(sum.mean, own.mean + other.mean, 1.5);
    // The range bias that phasor sum means is large (cm), so the test can tell.
    const double bias_m =
        wrap_pi(std::arg(predicted) - std::arg(own.phasor)) * sim::kSpeedOfLight / (4 * kPi * hz);
    EXPECT_GT(std::fabs(bias_m), 0.05);
}

TEST(TofInterference, AnotherFrequencyAddsItsDcAndNoBiasBeyondTheBeat) {
    // A at 21 MHz against B's 20 MHz: over B's 1 ms exposures the 1 MHz beat turns 1000
    // times, and its residue is at most |A| / (pi 1000) of A's amplitude.
    const std::string b = tof("b", 0.0, 20e6, "");
    const testing::LoadedScene both = testing::load_scene(scene(b + "," + tof("a", 0.3, 21e6, "")));
    const testing::LoadedScene alone = testing::load_scene(scene(b));
    const testing::LoadedScene a_only = testing::load_scene(
        scene(tof("b", 0.0, 20e6, R"(, "on_frames": {"every": 2, "first": 1})") + "," +
              tof("a", 0.3, 21e6, "")));
    const Taps own = taps(capture(alone, 0), kCentre);
    const Taps other = taps(capture(a_only, 0), kCentre);
    const Taps sum = taps(capture(both, 0), kCentre);
    ASSERT_GT(other.mean, 0.3 * own.mean);  // A's light is a real part of B's signal
    const double bound = std::abs(other.mean) / (kPi * 1000.0) / std::abs(own.phasor) + 2e-5;
    EXPECT_NEAR(wrap_pi(std::arg(sum.phasor) - std::arg(own.phasor)), 0.0, bound);
    EXPECT_LT(std::abs(other.phasor), std::abs(other.mean) / (kPi * 1000.0) + 4.0);
    EXPECT_NEAR(sum.mean, own.mean + other.mean, 1.5);  // DN rounding, as above
}

TEST(TofInterference, OnAlternateFramesNeitherSeesTheOther) {
    const std::string b = tof("b", 0.0, 20e6, R"(, "on_frames": {"every": 2, "first": 0})");
    const std::string a = tof("a", 0.3, 20e6, R"(, "on_frames": {"every": 2, "first": 1})");
    const testing::LoadedScene both = testing::load_scene(scene(b + "," + a));
    for (std::int64_t frame : {0, 2}) {
        const sim::Frame with = capture(both, 0, frame);
        const sim::Frame without = capture(both, 0, frame, false);
        for (int k = 0; k < 4; ++k) {
            const std::string tap = fmt::format("tof.f0.tap{}", k);
            const auto x = with.uints(tap), y = without.uints(tap);
            ASSERT_TRUE(std::equal(x.begin(), x.end(), y.begin())) << tap << " frame " << frame;
        }
    }
    // On frame 1 A is on and B dark: B sees A alone.
    EXPECT_GT(taps(capture(both, 0, 1), kCentre).mean, 1e4);
    EXPECT_EQ(taps(capture(both, 0, 1, false), kCentre).mean, 0.0);
}

TEST(TofInterference, AnEmitterNotSeenByOthersIsInvisible) {
    const std::string b = tof("b", 0.0, 20e6, "");
    const testing::LoadedScene hidden = testing::load_scene(
        scene(b + "," + tof("a", 0.3, 20e6, R"(, "seen_by_other_sensors": false)")));
    const sim::Frame with = capture(hidden, 0);
    const sim::Frame without = capture(hidden, 0, 0, false);
    const auto x = with.uints("tof.f0.tap1"), y = without.uints("tof.f0.tap1");
    EXPECT_TRUE(std::equal(x.begin(), x.end(), y.begin()));
}

TEST(TofInterference, ACamerasNirChannelSeesATofEmitterForThePartOfItsExposureItIsOn) {
    // A's emitter: 400 W, a cosine lobe (intensity P / pi cos theta), on for A's one 1 ms
    // exposure per frame; the camera at the origin integrates 10 ms from the same trigger:
    // it sees A's light for 1/10 of its exposure. At the wall point on its axis, with A at
    // (0.3, 0, 0): E = (P / pi) cos^2 / d^2 and L = rho E / pi, rho = 0.8 (the Lambertian grey's
    // NIR).
    const std::string camera = R"({"name": "cam", "type": "camera", "width": 9, "height": 5,
        "intrinsics": {"fx": 200, "fy": 200, "cx": 4, "cy": 2},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, 1, 0]},
        "exposure_s": 0.01, "ground_truth": false,
        "render": {"samples_per_pixel": 4, "max_bounces": 1, "pixel_filter": "point"}})";
    const testing::LoadedScene l = testing::load_scene(scene(
        camera + "," + tof("a", 0.3, 20e6, R"(, "profile": {"type": "cosine", "exponent": 1})"),
        R"({"model": "lambertian", "base_color": [0.8, 0.8, 0.8]})"));
    const sim::Frame frame = capture(l, 0);
    const double d2 = 0.3 * 0.3 + kWall * kWall;
    const double expected = 0.8 / kPi * (400.0 / kPi) * (kWall * kWall / d2) / d2 * 0.1;
    // Direct light of a point emitter through the pixel centre: exact to double rounding
    // and the float channel (6e-8).
    EXPECT_NEAR(frame.floats("NIR")[kCentre] / expected, 1.0, 1e-6);
    EXPECT_EQ(frame.floats("R")[kCentre], 0.0f);
    // Without the other sensors: dark.
    const sim::Frame dark = capture(l, 0, 0, false);
    EXPECT_EQ(dark.floats("NIR")[kCentre], 0.0f);
}

// A 9 x 5 gated pulsed camera at `x_m` looking along +z: two back-to-back 30 ns gates
// after 30 ns rectangular pulses, 1000 of them 1 us apart, a linear noise-free pixel.
std::string gated(const char* name, double x_m, const std::string& extra) {
    return fmt::format(R"({{"name": "{}", "type": "tof_pulsed", "width": 9, "height": 5,
        "intrinsics": {{"fx": 200, "fy": 200, "cx": 4, "cy": 2}},
        "pose": {{"position_m": [{}, 0, 0], "look_at_m": [{}, 0, 1], "up": [0, 1, 0]}},
        "mode": "gated", "pulse_width_s": 30e-9, "repetitions": 1000,
        "render": {{"samples_per_pixel": 4, "max_bounces": 1, "pixel_filter": "point"}},
        "pixel": {{"noise": false, "gain_dn_per_e": 1, "adc_bits": 32, "full_well_e": 1e12}}{}}})",
                       name, x_m, x_m, extra);
}

struct Gates {
    double g0 = 0.0, g1 = 0.0;
};
Gates gates_of(const sim::Frame& f) {
    return {double(f.uints("tof.gate0")[kCentre]), double(f.uints("tof.gate1")[kCentre])};
}

TEST(TofInterference, AGatedCameraSeesAnothersPulsesAtTheirTimes) {
    // A's train starts 5 ns after B's (its clock's offset), with the same 1 us period: each
    // of A's pulses reaches B's centre pixel 5 ns + path / c after one of B's triggers, and
    // with back-to-back gates of the pulse's width the delay is w G1 / (G0 + G1).
    const std::string a = gated("a", 0.3, R"(, "emitter": {"power_w": 2000},
        "clock": {"time_offset_s": 5e-9})");
    const std::string b = gated("b", 0.0, R"(, "emitter": {"power_w": 2000})");
    const testing::LoadedScene both = testing::load_scene(scene(b + "," + a));
    const testing::LoadedScene a_only = testing::load_scene(
        scene(gated("b", 0.0,
                    R"(, "emitter": {"power_w": 2000, "on_frames": {"every": 2, "first": 1}})") +
              "," + a));
    const testing::LoadedScene alone = testing::load_scene(scene(b));
    const Gates other = gates_of(capture(a_only, 0));
    const double tau = 30e-9 * other.g1 / (other.g0 + other.g1);
    ASSERT_GT(other.g0 + other.g1, 5e4);
    // DN rounding: 1 DN in 5e4 moves tau by 6e-13 s; A's train covers all but 5 ns of B's
    // 1 ms (5e-6 of its pulses are lost, which scales both gates alike).
    EXPECT_NEAR(tau, path_from(0.3) / sim::kSpeedOfLight + 5e-9, 1e-12);
    // Together: the sum of the two, to DN rounding.
    const Gates own = gates_of(capture(alone, 0));
    const Gates sum = gates_of(capture(both, 0));
    EXPECT_NEAR(sum.g0, own.g0 + other.g0, 1.5);
    EXPECT_NEAR(sum.g1, own.g1 + other.g1, 1.5);
}

TEST(TofInterference, AnotherPulsePeriodArrivesAsUnpulsedLight) {
    // A pulses every 1.1 us: its pulses drift across B's gates, so each gate gets A's mean
    // rate times its width: the two gates alike, whatever the delay.
    const std::string a = gated("a", 0.3, R"(, "emitter": {"power_w": 2000},
        "repetition_period_s": 1.1e-6)");
    const testing::LoadedScene a_only = testing::load_scene(
        scene(gated("b", 0.0,
                    R"(, "emitter": {"power_w": 2000, "on_frames": {"every": 2, "first": 1}})") +
              "," + a));
    const Gates other = gates_of(capture(a_only, 0));
    ASSERT_GT(other.g0, 10.0);
    EXPECT_NEAR(other.g0, other.g1, 1.0);
}

}  // namespace
}  // namespace depthsim::sensors
