// "type": "tof_pulsed" — a pulsed time-of-flight camera: gated (indirect ToF) or
// direct (a SPAD with a time-to-digital converter histogram per pixel).
//
// | key                | type        | unit | default            | meaning                       |
// |--------------------|-------------|------|--------------------|-------------------------------|
// | name, width, height, intrinsics, distortion, pose, lens: as for "camera", but lens |
// | f_number defaults to 1.2 and pixel pitch_m to 10e-6                                |
// | mode               | string      |      | "gated"            | gated or direct               |
// | emitter            | object      |      | 1 W, 850 nm        | tof_emitter.h; power_w is the |
// |                    |             |      |                    | PEAK optical power of a pulse |
// | pulse_shape        | string      |      | "rectangular"      | rectangular, gaussian,        |
// |                    |             |      |                    | trapezoid (pulse_shape.h)     |
// | pulse_width_s      | number      | s    | 30e-9 / 1e-9       | > 0, FWHM (gated / direct)    |
// | pulse_rise_s       | number      | s    | pulse_width_s / 4  | trapezoid: (0, pulse_width_s] |
// | render             | object      |      |                    | as for "tof_cw"               |
// | motion             | object      |      | none               | velocity_m_s, angular_velo-   |
// |                    |             |      |                    | city_deg_s; each frame at the |
// |                    |             |      |                    | pose of its time              |
// | ground_truth       | bool        |      | true               |                               |
// mode "gated":
// | pixel              | object      |      | NIR-only QE 0.35   | as for "tof_cw"               |
// | gates              | int         |      | 2                  | 2..16 integration gates       |
// | gate_delays_s      | list        | s    | back to back from 0| >= 0, gate starts after the   |
// |                    |             |      |                    | trigger, one per gate         |
// | gate_width_s       | num or list | s    | pulse_width_s      | > 0, per gate                 |
// | background_width_s | number      | s    | gate_width_s[0]    | > 0, the emitter-off exposure |
// | repetitions        | int         |      | 10000              | 1..1e9 pulses per frame       |
// | repetition_        | number      | s    | 1e-6               | > 0 and >= every gate's end   |
// | period_s           |             |      |                    | and the background width      |
// mode "direct":
// | pixel              | object      |      |                    | only pitch_m, fill_factor     |
// | bins               | int         |      | 256                | 1..16384, and width x height  |
// |                    |             |      |                    | x bins <= 2^27                |
// | bin_width_s        | number      | s    | 250e-12            | > 0, TDC bin                  |
// | cycles             | int         |      | 1000               | 1..2^24 laser pulses / frame  |
// | cycle_s            | number      | s    | bins x bin_width_s | >= bins x bin_width_s         |
// | spad               | object      |      |                    | pde (0.2, (0, 1]),            |
// |                    |             |      |                    | dark_count_rate_hz (100, >= 0)|
// |                    |             |      |                    | dead_time_s (20e-9, >= 0),    |
// |                    |             |      |                    | jitter_rms_s (50e-12, >= 0),  |
// |                    |             |      |                    | noise (true)                  |
//
// Keys of one mode given in the other are errors. Pulse energy = power_w x
// pulse_energy_s (the integral of the unit-peak shape, pulse_shape.h); the mean
// optical power is that energy times the repetition rate.

#include "sensors/tof/pulsed_tof_config.h"

#include "sensors/tof/cw_correlation_sink.h"
#include "sensors/tof/tof_blocks.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <string_view>

namespace depthsim::sensors {

using sim::Range;

namespace {

constexpr int kMaxGates = 16;
constexpr std::int64_t kMaxBins = 16384;
constexpr std::int64_t kMaxHistogramValues = std::int64_t{1} << 27;  // 1 GiB of doubles
// Counts are stored as float32, exact up to 2^24.
constexpr std::int64_t kMaxCycles = std::int64_t{1} << 24;

constexpr std::string_view kGatedKeys[] = {"gates",        "gate_delays_s",
                                           "gate_width_s", "background_width_s",
                                           "repetitions",  "repetition_period_s"};
constexpr std::string_view kDirectKeys[] = {"bins", "bin_width_s", "cycles", "cycle_s", "spad"};

void reject_keys(const sim::Params& block, std::span<const std::string_view> keys,
                 const char* mode) {
    for (std::string_view key : keys) {
        if (block.has(key)) {
            block.fail(key, fmt::format("only allowed with \"mode\": \"{}\"", mode));
        }
    }
}

PulseShape read_pulse(const sim::Params& block, double default_width) {
    const std::string shape =
        block.choice("pulse_shape", {"rectangular", "gaussian", "trapezoid"}, "rectangular");
    const double width = block.number("pulse_width_s", default_width, Range::positive());
    if (shape == "gaussian") return PulseShape::gaussian(width);
    if (shape == "trapezoid") {
        return PulseShape::trapezoid(
            width, block.number("pulse_rise_s", 0.25 * width, Range{0.0, width, true, false}));
    }
    if (block.has("pulse_rise_s"))
        block.fail("pulse_rise_s", "only allowed for pulse_shape \"trapezoid\"");
    return PulseShape::rectangular(width);
}

// Direct: a SPAD has no EMVA pixel; its photon detection efficiency (spad/pde)
// takes the place of the quantum efficiency, at the emitter's wavelength only.
void read_spad_pixel(const sim::Params& block, PulsedTofConfig& c) {
    c.array.pitch_m = kTofPitchM;
    if (const auto pixel = block.optional_object("pixel")) {
        pixel->allow_only({"pitch_m", "fill_factor"});
        c.array.pitch_m = pixel->number("pitch_m", kTofPitchM, Range::positive());
        c.array.fill_factor = pixel->number("fill_factor", 1.0, Range{0.0, 1.0, true, false});
        pixel->finish();
    }
    c.array.quantum_efficiency[0] = sim::make_spectrum(0.0, 0.0, 0.0, c.spad.pde);
    c.array.wavelength_m[sim::kNir] = c.emitter.wavelength_nm * 1e-9;
}

std::vector<double> widths(const sim::Params& block, std::size_t gates, double fallback) {
    if (!block.has("gate_width_s")) {
        block.record("gate_width_s", fallback);
        return std::vector<double>(gates, fallback);
    }
    if (block.raw("gate_width_s").is_number()) {
        return std::vector<double>(gates, block.number("gate_width_s", Range::positive()));
    }
    const nlohmann::json& value = block.raw("gate_width_s");
    if (!value.is_array() || value.size() != gates) {
        block.fail_value("gate_width_s", fmt::format("must be a number or a list of {}", gates));
    }
    return block.numbers("gate_width_s", gates, Range::positive());
}

void read_gated(const sim::Params& block, PulsedTofConfig& c) {
    reject_keys(block, kDirectKeys, "direct");
    std::size_t n = 2;
    if (block.has("gate_delays_s")) {
        const nlohmann::json& delays = block.raw("gate_delays_s");
        if (!delays.is_array() || delays.size() < 2 || delays.size() > kMaxGates) {
            block.fail_value("gate_delays_s",
                             fmt::format("must be a list of 2 to {} gate starts (s)", kMaxGates));
        }
        n = delays.size();
        if (block.has("gates") &&
            block.integer("gates", 2, kMaxGates) != static_cast<std::int64_t>(n)) {
            block.fail_value("gates",
                             fmt::format("must equal the length of gate_delays_s ({})", n));
        }
    } else {
        n = static_cast<std::size_t>(block.integer("gates", 2, 2, kMaxGates));
    }
    const std::vector<double> w = widths(block, n, c.pulse.width_s());
    std::vector<double> starts(n, 0.0);
    if (block.has("gate_delays_s")) {
        starts = block.numbers("gate_delays_s", n, Range::non_negative());
    } else {
        for (std::size_t k = 1; k < n; ++k) starts[k] = starts[k - 1] + w[k - 1];
        block.record("gate_delays_s", starts);
    }
    for (std::size_t k = 0; k < n; ++k) c.gates.push_back(Gate{starts[k], w[k]});
    c.background = Gate{0.0, block.number("background_width_s", w[0], Range::positive())};
    c.repetitions = block.integer("repetitions", 10000, 1, 1000000000);
    // The pulses follow one another: each gate (and the background window) fits in a period.
    double latest = c.background.width_s;
    for (const Gate& g : c.gates) latest = std::max(latest, g.end_s());
    c.repetition_period_s = block.number("repetition_period_s", std::max(1e-6, latest),
                                         Range{latest, sim::kInf, false, false});
    read_tof_pixel(block, c.emitter.wavelength_nm, c.array, c.pixel);
}

void read_direct(const sim::Params& block, PulsedTofConfig& c) {
    reject_keys(block, kGatedKeys, "gated");
    SpadParams& s = c.spad;
    const std::int64_t pixels = std::int64_t{c.camera.width} * c.camera.height;
    s.bins = static_cast<int>(block.integer("bins", 256, 1, kMaxBins));
    if (pixels * s.bins > kMaxHistogramValues) {
        block.fail_value("bins",
                         fmt::format("width x height x bins must be <= 2^27 ({} pixels)", pixels));
    }
    s.bin_width_s = block.number("bin_width_s", 250e-12, Range::positive());
    s.cycles = block.integer("cycles", 1000, 1, kMaxCycles);
    const double window = s.bins * s.bin_width_s;
    s.cycle_s = block.number("cycle_s", window, Range{window, sim::kInf, false, false});
    if (const auto spad = block.optional_object("spad")) {
        s.pde = spad->number("pde", 0.2, Range{0.0, 1.0, true, false});
        s.dark_count_rate_hz = spad->number("dark_count_rate_hz", 100.0, Range::non_negative());
        s.dead_time_s = spad->number("dead_time_s", 20e-9, Range::non_negative());
        s.jitter_rms_s = spad->number("jitter_rms_s", 50e-12, Range::non_negative());
        s.noise = spad->boolean("noise", true);
        spad->finish();
    } else {
        s.pde = 0.2;
        s.dark_count_rate_hz = 100.0;
        s.dead_time_s = 20e-9;
        s.jitter_rms_s = 50e-12;
        block.record("spad", {{"pde", s.pde},
                              {"dark_count_rate_hz", s.dark_count_rate_hz},
                              {"dead_time_s", s.dead_time_s},
                              {"jitter_rms_s", s.jitter_rms_s},
                              {"noise", s.noise}});
    }
    read_spad_pixel(block, c);
}

}  // namespace

int SpadParams::dead_bins() const {
    if (dead_time_s >= cycle_s) return bins;
    // Rounded up, with a tolerance so an exact multiple of the bin stays itself.
    const double d = std::ceil(dead_time_s / bin_width_s - 1e-9);
    return static_cast<int>(std::min<double>(d, bins));
}

nlohmann::json PulsedTofConfig::tof_json(const PixelModel* pixel_model) const {
    nlohmann::json j = pulse.to_json();
    j["mode"] = mode == Mode::kGated ? "gated" : "direct";
    j["peak_power_w"] = emitter.power_w;
    j["emitter_offset_m"] = {emitter.offset_m.x(), emitter.offset_m.y(), emitter.offset_m.z()};
    j["emitter"] = emitter.to_json();
    j["speed_of_light_m_s"] = kSpeedOfLight;
    if (mode == Mode::kGated) {
        std::vector<double> starts, widths_s;
        for (const Gate& g : gates) starts.push_back(g.start_s), widths_s.push_back(g.width_s);
        j["gates"] = gates.size();
        j["gate_start_s"] = starts;
        j["gate_width_s"] = widths_s;
        j["background_start_s"] = background.start_s;
        j["background_width_s"] = background.width_s;
        j["background_emitter"] = "off";
        j["repetitions"] = repetitions;
        j["repetition_period_s"] = repetition_period_s;
        j["black_level_dn"] = pixel.black_level_dn;
        j["gain_dn_per_e"] = pixel.gain_dn_per_e;
        j["adc_max_dn"] = pixel_model != nullptr ? pixel_model->max_dn() : 0u;
        j["full_well_e"] = pixel.full_well_e;
        j["read_noise_e"] = pixel.read_noise_e;
        j["saturation"] = pixel.saturation;
    } else {
        j["bins"] = spad.bins;
        j["bin_width_s"] = spad.bin_width_s;
        j["histogram_start_s"] = 0.0;
        j["cycles"] = spad.cycles;
        j["cycle_s"] = spad.cycle_s;
        j["jitter_rms_s"] = spad.jitter_rms_s;
        j["pde"] = spad.pde;
        j["dark_count_rate_hz"] = spad.dark_count_rate_hz;
        j["dead_time_s"] = spad.dead_time_s;
        j["dead_bins"] = spad.dead_bins();
        j["histogram_suffix"] = "_histogram";
        j["histogram_channels"] = "hist.b%04d";
    }
    return j;
}

PulsedTofConfig read_pulsed_tof_config(const sim::Params& block) {
    PulsedTofConfig c;
    c.camera = read_camera_config(block);
    c.motion = sim::read_motion(block.optional_object("motion"));
    c.mode = block.choice("mode", {"gated", "direct"}, "gated") == "gated"
                 ? PulsedTofConfig::Mode::kGated
                 : PulsedTofConfig::Mode::kDirect;
    const bool gated = c.mode == PulsedTofConfig::Mode::kGated;
    c.emitter = read_tof_emitter(block.optional_object("emitter"), false);
    c.pulse = read_pulse(block, gated ? 30e-9 : 1e-9);
    if (gated) {
        read_gated(block, c);
    } else {
        read_direct(block, c);
    }
    c.lens = read_lens(block.optional_object("lens"), c.camera.intrinsics.fx * c.array.pitch_m,
                       kTofFNumber);
    c.render = read_tof_render(block.optional_object("render"));
    c.ground_truth = block.boolean("ground_truth", true);
    return c;
}

}  // namespace depthsim::sensors
