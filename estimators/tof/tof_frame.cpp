// Reading a CW-ToF frame (format in tof_frame.h). Keys of the sidecar:
//
// | key                      | type      | unit  | default   | range                     |
// |--------------------------|-----------|-------|-----------|---------------------------|
// | sensor_type              | string    |       | required  | "tof_cw"                  |
// | width, height            | int       | px    | required  | the EXR's size            |
// | tof/modulation_hz        | num[F]    | Hz    | required  | F in 1..8, each > 0       |
// | tof/taps                 | int       |       | required  | 3..64 (samples N)         |
// | tof/tap_phase_deg        | num[taps] | deg   | required  | >= 3 distinct modulo 360  |
// | tof/black_level_dn       | num       | DN    | required  | >= 0                      |
// | tof/gain_dn_per_e        | num       | DN/e- | required  | > 0                       |
// | tof/adc_max_dn           | num       | DN    | required  | > black_level_dn          |
// | tof/emitter_offset_m     | num[3]    | m     | required  | finite                    |
// | tof/speed_of_light_m_s   | num       | m/s   | 299792458 | > 0                       |
// | tof/waveform             | string    |       | "sine"    | sine, square, trapezoid, table |
// | tof/exposure_s           | num[F]    | s     | absent    | each > 0                  |
// | sensor/pixel/read_noise_e| num       | e-    | 0         | >= 0                      |
// | sensor/pixel/full_well_e | num       | e-    | absent    | > 0                       |
// | sensor/pixel/saturation  | bool      |       | true      | full well clips           |
// | intrinsics, distortion   | objects   | px    | required if the emitter is offset |   |
//
// waveform and exposure_s are recorded but the inversion does not need them: every
// waveform is demodulated by its first harmonic (a non-sine one then has the "wiggling"
// error of cw_demodulation.cpp). Other sidecar keys are ignored.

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
// Read noise margin of the full-well saturation level: a clipped tap reads the full well
// plus read noise, so within 3 sigma below it is taken as clipped.
constexpr double kSaturationMarginSigma = 3.0;

std::vector<double> read_frequencies(const sim::Params& tof) {
    const nlohmann::json& raw = tof.raw("modulation_hz");
    if (!raw.is_array() || raw.empty() || raw.size() > kMaxFrequencies) {
        tof.fail_value("modulation_hz", fmt::format("must be an array of 1 to {} frequencies (Hz)",
                                                    kMaxFrequencies));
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

// Read noise and the full-well clip from the resolved scene-file pixel block, if recorded.
void read_pixel_noise(const sim::Params& root, TofCalibration& cal) {
    const std::optional<sim::Params> sensor = root.optional_object("sensor");
    const std::optional<sim::Params> pixel =
        sensor ? sensor->optional_object("pixel") : std::nullopt;
    if (!pixel) return;
    cal.read_noise_e = pixel->number("read_noise_e", 0.0, sim::Range::non_negative());
    const std::optional<double> full_well =
        pixel->optional_number("full_well_e", sim::Range::positive());
    if (full_well && pixel->boolean("saturation", true)) {
        const double clip =
            cal.black_level_dn +
            cal.gain_dn_per_e * (*full_well - kSaturationMarginSigma * cal.read_noise_e);
        cal.saturation_dn = std::min(cal.saturation_dn, clip);
    }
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

void check_tap_channels(const FrameFile& file, const TofCalibration& cal) {
    const std::string described =
        fmt::format("{}: /tof says {} frequencies x {} taps", file.metadata_name,
                    cal.frequency_count(), cal.tap_count());
    for (const sim::Channel& c : file.frame.channels()) {
        std::size_t i = 0;
        std::size_t k = 0;
        if (!parse_tap_name(c.name, i, k)) continue;
        if (i >= cal.frequency_count() || k >= cal.tap_count()) {
            throw sim::ConfigError(
                file.exr_name, "",
                fmt::format("channel {} does not match the sidecar ({})", c.name, described));
        }
        if (c.type() != sim::ChannelType::kUint32) {
            throw sim::ConfigError(
                file.exr_name, "",
                fmt::format("channel {} must be uint32 (DN), got float32", c.name));
        }
    }
    for (std::size_t i = 0; i < cal.frequency_count(); ++i) {
        for (std::size_t k = 0; k < cal.tap_count(); ++k) {
            if (file.frame.find(tap_channel_name(i, k)) == nullptr) {
                throw sim::ConfigError(
                    file.exr_name, "",
                    fmt::format("has no channel {} ({})", tap_channel_name(i, k), described));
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

FrameFile read_frame_file(const fs::path& exr_path) {
    FrameFile out;
    out.exr_name = exr_path.string();
    out.frame = sim::read_exr(exr_path);
    fs::path sidecar = exr_path;
    sidecar.replace_extension(".json");
    if (fs::exists(sidecar)) {
        out.metadata = sim::read_json_file(sidecar.string());
        out.metadata_name = sidecar.string();
        return out;
    }
    if (out.frame.metadata().empty()) {
        throw sim::ConfigError(
            out.exr_name, "",
            fmt::format("has no metadata: expected the sidecar {} beside it or the EXR header "
                        "attribute depthsim/metadata",
                        sidecar.filename().string()));
    }
    out.metadata = out.frame.metadata();
    out.metadata_name = out.exr_name + " (header depthsim/metadata)";
    return out;
}

std::string sensor_type(const FrameFile& file) {
    return sim::Params::root(file.metadata, file.metadata_name).string("sensor_type");
}

TofCalibration read_tof_calibration(const nlohmann::json& metadata, const std::string& file) {
    const sim::Params root = sim::Params::root(metadata, file);
    root.choice("sensor_type", {"tof_cw"});
    const sim::Params tof = root.object("tof");
    TofCalibration cal;
    cal.modulation_hz = read_frequencies(tof);
    cal.tap_phase_rad = read_tap_phases(tof);
    cal.black_level_dn = tof.number("black_level_dn", sim::Range::non_negative());
    cal.gain_dn_per_e = tof.number("gain_dn_per_e", sim::Range::positive());
    cal.adc_max_dn = tof.number("adc_max_dn", sim::Range::greater_than(cal.black_level_dn));
    cal.saturation_dn = cal.adc_max_dn;
    cal.emitter_offset_m = tof.vec3("emitter_offset_m");
    cal.speed_of_light_m_s = tof.number("speed_of_light_m_s", 299792458.0, sim::Range::positive());
    cal.waveform = tof.choice("waveform", {"sine", "square", "trapezoid", "table"}, "sine");
    if (tof.has("exposure_s")) {
        cal.exposure_s =
            tof.numbers("exposure_s", cal.modulation_hz.size(), sim::Range::positive());
    }
    read_pixel_noise(root, cal);
    return cal;
}

TofFrame make_tof_frame(FrameFile file) {
    TofFrame out;
    out.calibration = read_tof_calibration(file.metadata, file.metadata_name);
    const sim::Params root = sim::Params::root(file.metadata, file.metadata_name);
    const std::int64_t width = root.integer("width", 1, kMaxImageSide);
    const std::int64_t height = root.integer("height", 1, kMaxImageSide);
    if (width != file.frame.width() || height != file.frame.height()) {
        root.fail("", fmt::format("width x height {} x {} must equal the EXR's {} x {} ({})", width,
                                  height, file.frame.width(), file.frame.height(), file.exr_name));
    }
    check_tap_channels(file, out.calibration);
    out.width = file.frame.width();
    out.height = file.frame.height();
    if (!out.calibration.emitter_offset_m.isZero()) {
        out.camera.emplace(read_camera(root, out.width, out.height));
    }
    for (std::size_t i = 0; i < out.calibration.frequency_count(); ++i) {
        for (std::size_t k = 0; k < out.calibration.tap_count(); ++k) {
            sim::Channel* c = file.frame.find(tap_channel_name(i, k));
            out.taps.push_back(std::move(std::get<std::vector<std::uint32_t>>(c->data)));
        }
    }
    if (const sim::Channel* range = file.frame.find("range");
        range != nullptr && range->type() == sim::ChannelType::kFloat32) {
        out.ground_truth_range_m = std::get<std::vector<float>>(range->data);
    }
    out.metadata = std::move(file.metadata);
    out.exr_name = std::move(file.exr_name);
    out.metadata_name = std::move(file.metadata_name);
    return out;
}

TofFrame read_tof_frame(const fs::path& exr_path) {
    return make_tof_frame(read_frame_file(exr_path));
}

}  // namespace depthsim::estimators::tof
