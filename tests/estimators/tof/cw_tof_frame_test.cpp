// Reading a CW-ToF frame (estimators/tof/tof_frame.h): what a valid sidecar gives, every
// check that rejects a sidecar or the EXR's channels with its exact message, and where the
// metadata comes from (FRAME.json, else the EXR header).

#include "estimators/tof/tof_frame.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

namespace depthsim::estimators::tof {
namespace {

using json = nlohmann::json;
using ::testing::HasSubstr;

constexpr int kW = 4;
constexpr int kH = 3;

// The sidecar of a 3-frequency, 4-tap frame as the sensor writes it (the keys read).
json valid_sidecar() {
    return {{"sensor_type", "tof_cw"},
            {"width", kW},
            {"height", kH},
            {"intrinsics", {{"fx", 5.0}, {"fy", 5.0}, {"cx", 1.5}, {"cy", 1.0}}},
            {"tof",
             {{"modulation_hz", {80e6, 16e6, 120e6}},
              {"exposure_s", {1e-3, 1e-3, 1e-3}},
              {"taps", 4},
              {"pixel_taps", 4},
              {"tap_phase_deg", {0, 90, 180, 270}},
              {"waveform", "sine"},
              {"black_level_dn", 0},
              {"gain_dn_per_e", 0.25},
              {"adc_max_dn", 4095},
              {"emitter_offset_m", {0, 0, 0}},
              {"speed_of_light_m_s", 299792458}}},
            {"sensor", {{"pixel", {{"read_noise_e", 3}}}}}};
}

sim::Frame taps_frame(std::size_t frequencies = 3, std::size_t taps = 4) {
    sim::Frame frame(kW, kH);
    for (std::size_t i = 0; i < frequencies; ++i) {
        for (std::size_t k = 0; k < taps; ++k) frame.add_uint(tap_channel_name(i, k), "DN", "");
    }
    frame.add_float("range", "m", "", 2.5f);
    return frame;
}

TofFrame make(const json& sidecar, sim::Frame frame = taps_frame()) {
    return make_tof_frame(FrameFile{std::move(frame), sidecar, "f.exr", "f.json"});
}

std::string error_of(const std::function<void(json&)>& edit, sim::Frame frame = taps_frame()) {
    json sidecar = valid_sidecar();
    edit(sidecar);
    try {
        make(sidecar, std::move(frame));
    } catch (const sim::ConfigError& e) {
        return e.what();
    }
    return "no error";
}

TEST(CwTofFrame, ReadsTheCalibrationAndKeepsTheGroundTruthRange) {
    const TofFrame f = make(valid_sidecar());
    EXPECT_EQ(f.width, kW);
    EXPECT_EQ(f.calibration.modulation_hz, (std::vector<double>{80e6, 16e6, 120e6}));
    EXPECT_EQ(f.calibration.tap_count(), 4u);
    EXPECT_DOUBLE_EQ(f.calibration.tap_phase_rad[1], sim::kPi / 2.0);
    EXPECT_EQ(f.calibration.gain_dn_per_e, 0.25);
    EXPECT_EQ(f.calibration.saturation_dn, 4095.0);
    EXPECT_EQ(f.calibration.read_noise_e, 3.0);
    EXPECT_EQ(f.calibration.exposure_s.size(), 3u);
    EXPECT_FALSE(f.camera.has_value());  // the emitter is at the camera centre
    EXPECT_EQ(f.taps.size(), 12u);
    ASSERT_TRUE(f.ground_truth_range_m.has_value());
    EXPECT_EQ((*f.ground_truth_range_m)[0], 2.5f);
    // Optional keys: waveform, exposure_s, speed_of_light_m_s, the sensor block.
    json minimal = valid_sidecar();
    minimal["tof"].erase("waveform");
    minimal["tof"].erase("exposure_s");
    minimal["tof"].erase("speed_of_light_m_s");
    minimal.erase("sensor");
    const TofFrame m = make(minimal);
    EXPECT_EQ(m.calibration.waveform, "sine");
    EXPECT_TRUE(m.calibration.exposure_s.empty());
    EXPECT_EQ(m.calibration.read_noise_e, 0.0);
}

TEST(CwTofFrame, RejectsEveryBadSidecarFieldNamingItsPath) {
    const std::vector<std::pair<std::function<void(json&)>, std::string>> cases = {
        {[](json& j) { j.erase("sensor_type"); }, "f.json: /sensor_type: is required"},
        {[](json& j) { j["sensor_type"] = "tof_pulsed"; },
         "f.json: /sensor_type: must be one of \"tof_cw\", got \"tof_pulsed\""},
        {[](json& j) { j.erase("tof"); }, "f.json: /tof: is required (an object)"},
        {[](json& j) { j["tof"] = "yes"; }, "f.json: /tof: must be an object, got \"yes\""},
        {[](json& j) { j["tof"].erase("modulation_hz"); },
         "f.json: /tof/modulation_hz: is required"},
        {[](json& j) { j["tof"]["modulation_hz"] = "fast"; },
         "f.json: /tof/modulation_hz: must be an array of 1 to 8 frequencies (Hz), got \"fast\""},
        {[](json& j) { j["tof"]["modulation_hz"] = json::array(); },
         "f.json: /tof/modulation_hz: must be an array of 1 to 8 frequencies (Hz), got []"},
        {[](json& j) { j["tof"]["modulation_hz"][1] = -1; },
         "f.json: /tof/modulation_hz/1: must be > 0, got -1"},
        {[](json& j) { j["tof"]["modulation_hz"][2] = "x"; },
         "f.json: /tof/modulation_hz: must be an array of 3 numbers, each > 0, got"},
        {[](json& j) { j["tof"].erase("taps"); }, "f.json: /tof/taps: is required"},
        {[](json& j) { j["tof"]["taps"] = 2; },
         "f.json: /tof/taps: must be an integer in [3, 64], got 2"},
        {[](json& j) { j["tof"]["taps"] = 4.5; },
         "f.json: /tof/taps: must be an integer in [3, 64], got 4.5"},
        {[](json& j) { j["tof"].erase("tap_phase_deg"); },
         "f.json: /tof/tap_phase_deg: is required"},
        {[](json& j) {
             j["tof"]["tap_phase_deg"] = {0, 90};
         },
         "f.json: /tof/tap_phase_deg: must be an array of 4 numbers, got [0,90]"},
        {[](json& j) {
             j["tof"]["tap_phase_deg"] = {0, 360, 180, 180};
         },
         "f.json: /tof/tap_phase_deg: must hold at least 3 phases distinct modulo 360, got "
         "[0,360,180,180]"},
        {[](json& j) { j["tof"].erase("black_level_dn"); },
         "f.json: /tof/black_level_dn: is required"},
        {[](json& j) { j["tof"]["black_level_dn"] = -1; },
         "f.json: /tof/black_level_dn: must be >= 0, got -1"},
        {[](json& j) { j["tof"]["gain_dn_per_e"] = 0; },
         "f.json: /tof/gain_dn_per_e: must be > 0, got 0"},
        {[](json& j) { j["tof"]["gain_dn_per_e"] = "1"; },
         "f.json: /tof/gain_dn_per_e: must be a number, got \"1\""},
        {[](json& j) { j["tof"].erase("adc_max_dn"); }, "f.json: /tof/adc_max_dn: is required"},
        {[](json& j) {
             j["tof"]["black_level_dn"] = 100;
             j["tof"]["adc_max_dn"] = 50;
         },
         "f.json: /tof/adc_max_dn: must be > 100, got 50"},
        {[](json& j) { j["tof"].erase("emitter_offset_m"); },
         "f.json: /tof/emitter_offset_m: is required"},
        {[](json& j) {
             j["tof"]["emitter_offset_m"] = {0, 0};
         },
         "f.json: /tof/emitter_offset_m: must be an array of 3 numbers, got [0,0]"},
        {[](json& j) { j["tof"]["speed_of_light_m_s"] = "fast"; },
         "f.json: /tof/speed_of_light_m_s: must be a number, got \"fast\""},
        {[](json& j) { j["tof"]["speed_of_light_m_s"] = 0; },
         "f.json: /tof/speed_of_light_m_s: must be > 0, got 0"},
        {[](json& j) { j["tof"]["waveform"] = "saw"; },
         "f.json: /tof/waveform: must be one of \"sine\", \"square\", \"trapezoid\", \"table\", "
         "got "
         "\"saw\""},
        {[](json& j) { j["tof"]["exposure_s"] = {1e-3}; },
         "f.json: /tof/exposure_s: must be an array of 3 numbers, each > 0, got [0.001]"},
        {[](json& j) { j["tof"]["exposure_s"][0] = 0; },
         "f.json: /tof/exposure_s/0: must be > 0, got 0"},
        {[](json& j) { j["sensor"] = 1; }, "f.json: /sensor: must be an object, got 1"},
        {[](json& j) { j["sensor"]["pixel"] = "p"; },
         "f.json: /sensor/pixel: must be an object, got \"p\""},
        {[](json& j) { j["sensor"]["pixel"]["read_noise_e"] = -1; },
         "f.json: /sensor/pixel/read_noise_e: must be >= 0, got -1"},
        {[](json& j) { j["sensor"]["pixel"]["full_well_e"] = 0; },
         "f.json: /sensor/pixel/full_well_e: must be > 0, got 0"},
        {[](json& j) {
             j["sensor"]["pixel"]["full_well_e"] = 100;
             j["sensor"]["pixel"]["saturation"] = "yes";
         },
         "f.json: /sensor/pixel/saturation: must be true or false, got \"yes\""},
        {[](json& j) { j.erase("width"); }, "f.json: /width: is required"},
        {[](json& j) { j["height"] = 0; },
         "f.json: /height: must be an integer in [1, 65536], got 0"},
        {[](json& j) { j["width"] = 5; },
         "f.json: width x height 5 x 3 must equal the EXR's 4 x 3 (f.exr)"},
        {[](json& j) {
             j["tof"]["emitter_offset_m"] = {0.05, 0, 0};
             j.erase("intrinsics");
         },
         "f.json: /intrinsics: is required (an object)"},
        {[](json& j) {
             j["tof"]["emitter_offset_m"] = {0.05, 0, 0};
             j["intrinsics"]["fx"] = -5;
         },
         "f.json: /intrinsics/fx: must be > 0, got -5"},
    };
    for (const auto& [edit, message] : cases) {
        EXPECT_THAT(error_of(edit), HasSubstr(message));
        EXPECT_THAT(error_of(edit), ::testing::StartsWith(message.substr(0, 8)));
    }
    EXPECT_THROW(make_tof_frame(FrameFile{taps_frame(), json::array(), "f.exr", "f.json"}),
                 sim::ConfigError);
}

TEST(CwTofFrame, RejectsMissingWrongAndStrayTapChannels) {
    const auto no_edit = [](json&) {};
    EXPECT_EQ(error_of(no_edit, taps_frame(3, 3)),
              "f.exr: has no channel tof.f0.tap3 (f.json: /tof says 3 frequencies x 4 taps)");
    EXPECT_EQ(error_of(no_edit, taps_frame(2, 4)),
              "f.exr: has no channel tof.f2.tap0 (f.json: /tof says 3 frequencies x 4 taps)");
    EXPECT_EQ(error_of(no_edit, taps_frame(4, 4)),
              "f.exr: channel tof.f3.tap0 does not match the sidecar (f.json: /tof says 3 "
              "frequencies x 4 taps)");
    sim::Frame wrong(kW, kH);
    for (std::size_t i = 0; i < 3; ++i) {
        for (std::size_t k = 0; k < 4; ++k) {
            if (i == 1 && k == 2) {
                wrong.add_float(tap_channel_name(i, k), "DN", "");
            } else {
                wrong.add_uint(tap_channel_name(i, k), "DN", "");
            }
        }
    }
    EXPECT_EQ(error_of(no_edit, std::move(wrong)),
              "f.exr: channel tof.f1.tap2 must be uint32 (DN), got float32");
    sim::Frame none(kW, kH);
    EXPECT_EQ(error_of(no_edit, std::move(none)),
              "f.exr: has no channel tof.f0.tap0 (f.json: /tof says 3 frequencies x 4 taps)");
}

TEST(CwTofFrame, TakesTheSidecarElseTheExrHeader) {
    const testing::ScratchDir dir;
    sim::Frame frame = taps_frame();
    json header = valid_sidecar();
    header["tof"]["gain_dn_per_e"] = 2.0;
    frame.metadata() = header;
    sim::write_exr(frame, dir / "a.exr");
    EXPECT_EQ(read_tof_frame(dir / "a.exr").calibration.gain_dn_per_e, 2.0);
    EXPECT_THAT(read_tof_frame(dir / "a.exr").metadata_name,
                HasSubstr("a.exr (header depthsim/metadata)"));
    dir.write("a.json", valid_sidecar().dump());
    EXPECT_EQ(read_tof_frame(dir / "a.exr").calibration.gain_dn_per_e, 0.25);
    EXPECT_EQ(sensor_type(read_frame_file(dir / "a.exr")), "tof_cw");

    sim::Frame bare = taps_frame();
    sim::write_exr(bare, dir / "bare.exr");
    EXPECT_THAT(
        [&] { read_frame_file(dir / "bare.exr"); },
        ::testing::ThrowsMessage<sim::ConfigError>(HasSubstr(
            "bare.exr: has no metadata: expected the sidecar bare.json beside it or the EXR "
            "header attribute depthsim/metadata")));
    EXPECT_THAT([&] { read_frame_file(dir / "none.exr"); },
                ::testing::ThrowsMessage<sim::IoError>(HasSubstr("none.exr: cannot read EXR")));
    dir.write("bad.json", "{\"sensor_type\": 3}");
    sim::write_exr(frame, dir / "bad.exr");
    EXPECT_THAT([&] { sensor_type(read_frame_file(dir / "bad.exr")); },
                ::testing::ThrowsMessage<sim::ConfigError>(
                    HasSubstr("bad.json: /sensor_type: must be a string, got 3")));
}

}  // namespace
}  // namespace depthsim::estimators::tof
