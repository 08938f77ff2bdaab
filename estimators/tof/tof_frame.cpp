// Reading a CW-ToF frame (format in tof_frame.h). Keys of the sidecar's "tof" block:
//
// | key                 | type      | unit  | default    | range                        |
// |---------------------|-----------|-------|------------|------------------------------|
// | modulation_hz       | num[F]    | Hz    | required   | F in 1..8, each > 0          |
// | taps                | int       |       | required   | 3..64                        |
// | tap_phase_deg       | num[taps] | deg   | required   | >= 3 distinct modulo 360     |
// | waveform            | string    |       | required   | sine, square, trapezoid, table |
// | modulation_contrast | num       | 1     | required   | (0, 1]                       |
// | exposure_s          | num[F]    | s     | required   | each > 0                     |
// | black_level_dn      | num       | DN    | required   | >= 0                         |
// | gain_dn_per_e       | num       | DN/e- | required   | > 0                          |
// | adc_max_dn          | num       | DN    | required   | > black_level_dn             |
// | emitter_offset_m    | num[3]    | m     | required   | finite                       |
// | speed_of_light_m_s  | num       | m/s   | 299792458  | > 0                          |
//
// waveform, modulation_contrast and exposure_s are validated and recorded but the
// inversion does not need them: every waveform is demodulated by its first harmonic.

#include "estimators/tof/tof_frame.h"

#include "estimators/tof/cw_demodulation.h"
#include "estimators/tof/phase_unwrapping.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/lens_params.h"
#include "sim/params.h"

#include <fmt/format.h>

#include <charconv>
#include <string_view>

namespace depthsim::estimators::tof {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kMaxTaps = 64;
constexpr std::int64_t kMaxImageSide = 1 << 16;

std::vector<double> read_frequencies(const sim::Params& tof) {
    const nlohmann::json& raw = tof.raw("modulation_hz");
    if (!raw.is_array() || raw.empty() || raw.size() > kMaxFrequencies) {
        tof.fail_value("modulation_hz",
                       fmt::format("must be an array of 1 to {} frequencies (Hz)", kMaxFrequencies));
    }
    return tof.numbers("modulation_hz", raw.size(), sim::Range::positive());
}

std::vector<double> read_tap_phases(const sim::Params& tof) {
    const auto taps = static_cast<std::size_t>(tof.integer("taps", 3, kMaxTaps));
    std::vector<double> phases = tof.numbers("tap_phase_deg", taps);
    for (double& p : phases) p = sim::radians(p);
    if (distinct_phase_count(phases) < 3) {
        tof.fail_value("tap_phase_deg", "must hold at least 3 phases distinct modulo 360");
    }
    return phases;
}

// "tof.f<i>.tap<k>" -> (i, k); false for any other name.
bool parse_tap_name(std::string_view name, std::size_t& i, std::size_t& k) {
    const auto number = [](std::string_view& s, std::size_t& out) {
        const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
        if (ec != std::errc() || ptr == s.data()) return false;
        s.remove_prefix(static_cast<std::size_t>(ptr - s.data()));
        return true;
    };
    if (!name.starts_with("tof.f")) return false;
    name.remove_prefix(5);
    if (!number(name, i) || !name.starts_with(".tap")) return false;
    name.remove_prefix(4);
    return number(name, k) && name.empty();
}

void check_tap_channels(const sim::Frame& frame, const TofCalibration& cal,
                        const std::string& exr_name, const std::string& metadata_name) {
    const std::size_t f_count = cal.frequency_count();
    const std::size_t n_taps = cal.tap_count();
    const std::string described = fmt::format("{}: /tof says {} frequencies x {} taps",
                                              metadata_name, f_count, n_taps);
    bool any = false;
    for (const sim::Channel& c : frame.channels()) {
        std::size_t i = 0;
        std::size_t k = 0;
        if (!parse_tap_name(c.name, i, k)) continue;
        any = true;
        if (i >= f_count || k >= n_taps) {
            throw sim::ConfigError(exr_name, "",
                                   fmt::format("channel {} does not match the sidecar ({})",
                                               c.name, described));
        }
        if (c.type() != sim::ChannelType::kUint32) {
            throw sim::ConfigError(exr_name, "",
                                   fmt::format("channel {} must be uint32 (DN), got float32",
                                               c.name));
        }
    }
    if (!any) {
        throw sim::ConfigError(exr_name, "",
                               "has no CW-ToF tap channels tof.f<i>.tap<k> (not a tof_cw frame?)");
    }
    for (std::size_t i = 0; i < f_count; ++i) {
        for (std::size_t k = 0; k < n_taps; ++k) {
            if (frame.find(tap_channel_name(i, k)) == nullptr) {
                throw sim::ConfigError(exr_name, "",
                                       fmt::format("has no channel {} ({})",
                                                   tap_channel_name(i, k), described));
            }
        }
    }
}

// The pixel rays, needed to turn the half path into a range when the emitter is off the
// camera centre.
sim::CameraModel read_camera(const sim::Params& root, int width, int height) {
    const sim::Intrinsics k = sim::read_intrinsics(root.object("intrinsics"), width, height);
    const std::optional<sim::Params> d = root.optional_object("distortion");
    const sim::Distortion distortion = d ? sim::read_distortion(*d) : sim::Distortion{};
    return sim::CameraModel(width, height, k, distortion);
}

}  // namespace

std::string tap_channel_name(std::size_t i, std::size_t k) {
    return fmt::format("tof.f{}.tap{}", i, k);
}

TofCalibration read_tof_calibration(const nlohmann::json& metadata, const std::string& file) {
    const sim::Params root = sim::Params::root(metadata, file);
    root.choice("sensor_type", {"tof_cw"});
    const sim::Params tof = root.object("tof");
    TofCalibration cal;
    cal.modulation_hz = read_frequencies(tof);
    cal.tap_phase_rad = read_tap_phases(tof);
    cal.waveform = tof.choice("waveform", {"sine", "square", "trapezoid", "table"});
    cal.modulation_contrast = tof.number("modulation_contrast", sim::Range{0.0, 1.0, true, false});
    cal.exposure_s = tof.numbers("exposure_s", cal.modulation_hz.size(), sim::Range::positive());
    cal.black_level_dn = tof.number("black_level_dn", sim::Range::non_negative());
    cal.gain_dn_per_e = tof.number("gain_dn_per_e", sim::Range::positive());
    cal.adc_max_dn = tof.number("adc_max_dn", sim::Range::greater_than(cal.black_level_dn));
    cal.emitter_offset_m = tof.vec3("emitter_offset_m");
    cal.speed_of_light_m_s = tof.number("speed_of_light_m_s", 299792458.0, sim::Range::positive());
    return cal;
}

TofFrame make_tof_frame(sim::Frame frame, const nlohmann::json& metadata,
                        const std::string& exr_name, const std::string& metadata_name) {
    TofFrame out;
    out.calibration = read_tof_calibration(metadata, metadata_name);
    const sim::Params root = sim::Params::root(metadata, metadata_name);
    const std::int64_t width = root.integer("width", 1, kMaxImageSide);
    const std::int64_t height = root.integer("height", 1, kMaxImageSide);
    if (width != frame.width() || height != frame.height()) {
        root.fail("", fmt::format("width x height {} x {} must equal the EXR's {} x {} ({})",
                                  width, height, frame.width(), frame.height(), exr_name));
    }
    check_tap_channels(frame, out.calibration, exr_name, metadata_name);
    out.width = frame.width();
    out.height = frame.height();
    if (!out.calibration.emitter_offset_m.isZero()) {
        out.camera.emplace(read_camera(root, out.width, out.height));
    }
    for (std::size_t i = 0; i < out.calibration.frequency_count(); ++i) {
        for (std::size_t k = 0; k < out.calibration.tap_count(); ++k) {
            sim::Channel* c = frame.find(tap_channel_name(i, k));
            out.taps.push_back(std::move(std::get<std::vector<std::uint32_t>>(c->data)));
        }
    }
    out.metadata = metadata;
    out.exr_name = exr_name;
    out.metadata_name = metadata_name;
    return out;
}

TofFrame read_tof_frame(const fs::path& exr_path) {
    sim::Frame frame = sim::read_exr(exr_path);
    fs::path sidecar = exr_path;
    sidecar.replace_extension(".json");
    if (fs::exists(sidecar)) {
        const nlohmann::json metadata = sim::read_json_file(sidecar.string());
        return make_tof_frame(std::move(frame), metadata, exr_path.string(), sidecar.string());
    }
    if (frame.metadata().empty()) {
        throw sim::ConfigError(
            exr_path.string(), "",
            fmt::format("has no metadata: expected the sidecar {} beside it or the EXR header "
                        "attribute depthsim/metadata",
                        sidecar.filename().string()));
    }
    const nlohmann::json metadata = frame.metadata();
    return make_tof_frame(std::move(frame), metadata, exr_path.string(),
                          exr_path.string() + " (header depthsim/metadata)");
}

}  // namespace depthsim::estimators::tof
