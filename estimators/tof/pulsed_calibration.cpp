// Reading the "tof" block of a tof_pulsed sidecar. Keys of both modes:
//
// | key                | type    | unit | default   | range                              |
// |--------------------|---------|------|-----------|------------------------------------|
// | mode               | string  |      | required  | gated, direct                      |
// | pulse_shape        | string  |      | required  | rectangular, gaussian, trapezoid   |
// | pulse_width_s      | num     | s    | required  | > 0 (FWHM)                         |
// | pulse_rise_s       | num     | s    | trapezoid | (0, pulse_width_s]                 |
// | emitter_offset_m   | num[3]  | m    | required  | finite                             |
// | speed_of_light_m_s | num     | m/s  | 299792458 | > 0                                |
// gated:
// | gate_start_s       | num[N]  | s    | required  | N in 2..16, finite                 |
// | gate_width_s       | num[N]  | s    | required  | > 0                                |
// | background_width_s | num     | s    | required  | > 0                                |
// | black_level_dn     | num     | DN   | required  | >= 0                               |
// | gain_dn_per_e      | num     | DN/e-| required  | > 0                                |
// | adc_max_dn         | num     | DN   | required  | > black_level_dn                   |
// direct:
// | bins               | int     |      | required  | 1..16384                           |
// | bin_width_s        | num     | s    | required  | > 0                                |
// | histogram_start_s  | num     | s    | 0         | finite: time of bin 0's start      |
// | cycles             | int     |      | required  | >= 1                               |
// | dead_bins          | int     |      | required  | 0..bins                            |
// | jitter_rms_s       | num     | s    | 0         | >= 0                               |
//
// Also read: sensor_type ("tof_pulsed"), width, height, and intrinsics / distortion
// when emitter_offset_m is not zero.

#include "estimators/tof/pulsed_calibration.h"

#include "sim/error.h"
#include "sim/lens_params.h"
#include "sim/params.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace depthsim::estimators::tof {

using sim::Range;

namespace {

constexpr std::int64_t kMaxImageSide = 1 << 16;

sensors::PulseShape read_pulse(const sim::Params& tof) {
    const std::string shape = tof.choice("pulse_shape", {"rectangular", "gaussian", "trapezoid"});
    const double width = tof.number("pulse_width_s", Range::positive());
    if (shape == "gaussian") return sensors::PulseShape::gaussian(width);
    if (shape == "trapezoid") {
        return sensors::PulseShape::trapezoid(
            width, tof.number("pulse_rise_s", Range{0.0, width, true, false}));
    }
    return sensors::PulseShape::rectangular(width);
}

void read_gated(const sim::Params& tof, PulsedCalibration& cal) {
    const nlohmann::json& starts = tof.raw("gate_start_s");
    if (!starts.is_array() || starts.size() < 2 || starts.size() > 16) {
        tof.fail_value("gate_start_s", "must be an array of 2 to 16 gate starts (s)");
    }
    const std::vector<double> s = tof.numbers("gate_start_s", starts.size());
    const std::vector<double> w = tof.numbers("gate_width_s", starts.size(), Range::positive());
    for (std::size_t k = 0; k < s.size(); ++k) cal.gates.push_back(GateWindow{s[k], w[k]});
    cal.background_width_s = tof.number("background_width_s", Range::positive());
    cal.black_level_dn = tof.number("black_level_dn", Range::non_negative());
    cal.gain_dn_per_e = tof.number("gain_dn_per_e", Range::positive());
    cal.adc_max_dn = tof.number("adc_max_dn", Range::greater_than(cal.black_level_dn));
    cal.saturation_dn = cal.adc_max_dn;
    const std::optional<double> full_well = tof.optional_number("full_well_e", Range::positive());
    const double read_noise = tof.number("read_noise_e", 0.0, Range::non_negative());
    if (full_well && tof.boolean("saturation", true)) {
        cal.saturation_dn =
            std::min(cal.saturation_dn,
                     cal.black_level_dn + cal.gain_dn_per_e * (*full_well - 3.0 * read_noise));
    }
}

void read_direct(const sim::Params& tof, PulsedCalibration& cal) {
    cal.bins = static_cast<int>(tof.integer("bins", 1, 16384));
    cal.bin_width_s = tof.number("bin_width_s", Range::positive());
    cal.histogram_start_s = tof.number("histogram_start_s", 0.0, Range::any());
    cal.cycles = tof.integer("cycles", 1, std::int64_t{1} << 40);
    cal.dead_bins = static_cast<int>(tof.integer("dead_bins", 0, cal.bins));
    cal.jitter_rms_s = tof.number("jitter_rms_s", 0.0, Range::non_negative());
}

}  // namespace

PulsedCalibration read_pulsed_calibration(const nlohmann::json& metadata, const std::string& file) {
    if (!metadata.is_object()) {
        throw sim::ConfigError(file, "",
                               "must be a JSON object (the sidecar of a tof_pulsed frame)");
    }
    const sim::Params root = sim::Params::root(metadata, file);
    root.choice("sensor_type", {"tof_pulsed"});
    const sim::Params tof = root.object("tof");
    PulsedCalibration cal;
    cal.mode = tof.choice("mode", {"gated", "direct"}) == "gated"
                   ? PulsedCalibration::Mode::kGated
                   : PulsedCalibration::Mode::kDirect;
    cal.pulse = read_pulse(tof);
    if (cal.mode == PulsedCalibration::Mode::kGated) {
        read_gated(tof, cal);
    } else {
        read_direct(tof, cal);
    }
    cal.emitter_offset_m = tof.vec3("emitter_offset_m");
    cal.speed_of_light_m_s = tof.number("speed_of_light_m_s", 299792458.0, Range::positive());
    if (!cal.emitter_offset_m.isZero()) {
        const int width = static_cast<int>(root.integer("width", 1, kMaxImageSide));
        const int height = static_cast<int>(root.integer("height", 1, kMaxImageSide));
        const sim::Intrinsics k = sim::read_intrinsics(root.object("intrinsics"), width, height);
        const std::optional<sim::Params> d = root.optional_object("distortion");
        cal.camera.emplace(width, height, k, d ? sim::read_distortion(*d) : sim::Distortion{});
    }
    return cal;
}

}  // namespace depthsim::estimators::tof
