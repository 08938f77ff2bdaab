// "type": "tof_cw" — a continuous-wave time-of-flight camera.
//
// | key                 | type        | unit | default       | meaning                          |
// |---------------------|-------------|------|---------------|----------------------------------|
// | name, width, height, intrinsics, distortion, pose, lens: as for "camera", but   |
// | lens f_number defaults to 1.2 and pixel pitch_m to 10e-6                        |
// | motion              | object      |      | none          | velocity_m_s, angular_velocity_deg_s |
// | pixel               | object      |      | NIR-only QE   | as for "camera"; quantum_efficiency |
// |                     |             |      |               | defaults to 0.35 in NIR, 0 else  |
// | emitter             | object      |      | 1 W, 850 nm   | sensors/tof/tof_emitter.h        |
// | modulation_hz       | num or list | Hz   | 20e6          | > 0, one or more frequencies     |
// | exposure_s          | num or list | s    | 1e-3          | > 0, per frequency               |
// | taps                | int         |      | 4             | 2, 3 or 4 storage nodes          |
// | tap_phase_deg       | list        | deg  | even spacing  | one per correlation sample       |
// | waveform            | string      |      | "sine"        | sine, square, trapezoid, table   |
// | rise_fraction       | number      |      | 0.25          | (0, 1], trapezoid edges          |
// | correlation         | list        |      |               | table: >= 8 samples of C(x)      |
// | modulation_contrast | number      |      | 0.8           | (0, 1]                           |
// | tap_sequence        | string      |      | simultaneous  | or "sequential": one sample per  |
// |                     |             |      |               | exposure                         |
// | readout_s, idle_s   | number      | s    | 0             | >= 0: after each exposure, after |
// |                     |             |      |               | each frequency                   |
// | render              | object      |      |               | samples_per_pixel (4),           |
// |                     |             |      |               | max_bounces (2), russian_roulette|
// |                     |             |      |               | roulette_after, pixel_filter,    |
// |                     |             |      |               | sampler                          |
// | fpn                 | object      |      | all 0         | tap_gain_mismatch (std, fraction)|
// |                     |             |      |               | tap_offset_mismatch_e (std, e-), |
// |                     |             |      |               | phase_offset_deg (std per pixel) |
// | transient           | object      |      | none          | bins (1..4096), bin_width_m: a   |
// |                     |             |      |               | per-pixel histogram of path      |
// |                     |             |      |               | lengths, <frame>_transient.exr   |
// | ground_truth        | bool        |      | true          |                                  |
//
// Correlation samples per frequency: `taps` of them for 3 or 4 taps (phases 360/N
// apart, all in one exposure); 4 for a 2-tap pixel, captured as two exposures of
// complementary pairs (0, 180 then 90, 270 degrees). With "sequential", every
// sample is its own exposure. Exposures follow one another: exposure_s + readout_s
// each, idle_s after each frequency; a moving sensor is posed at the middle of each.

#include "sensors/tof/cw_tof_config.h"

#include "sensors/tof/cw_correlation_sink.h"
#include "sensors/tof/tof_blocks.h"
#include "sim/lens_params.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace depthsim::sensors {

using sim::Range;

namespace {

// A number or a list of numbers at `key`, each in `range`; `count` (if non-zero)
// broadcasts a single number to that many entries or requires that many.
std::vector<double> number_or_list(const sim::Params& block, const char* key, double fallback,
                                   Range range, std::size_t count) {
    if (!block.has(key)) {
        block.record(key, fallback);
        return std::vector<double>(count == 0 ? 1 : count, fallback);
    }
    if (block.raw(key).is_number()) {
        return std::vector<double>(count == 0 ? 1 : count, block.number(key, range));
    }
    const nlohmann::json& value = block.raw(key);
    if (!value.is_array() || value.empty() || (count != 0 && value.size() != count)) {
        block.fail_value(key, count == 0 ? std::string("must be a number or a non-empty list")
                                         : fmt::format("must be a number or a list of {}", count));
    }
    return block.numbers(key, value.size(), range);
}

Correlation read_correlation(const sim::Params& block) {
    const std::string waveform =
        block.choice("waveform", {"sine", "square", "trapezoid", "table"}, "sine");
    if (waveform == "square") return Correlation::square();
    if (waveform == "trapezoid") {
        return Correlation::trapezoid(
            block.number("rise_fraction", 0.25, Range{0.0, 1.0, true, false}));
    }
    if (waveform == "table") {
        const nlohmann::json& value = block.raw("correlation");
        if (!value.is_array() || value.size() < 8) {
            block.fail_value("correlation", "must be a list of at least 8 samples over one period");
        }
        std::vector<double> samples = block.numbers("correlation", value.size());
        double lo = samples[0], hi = samples[0];
        for (double v : samples) lo = std::min(lo, v), hi = std::max(hi, v);
        if (!(hi > lo)) block.fail("correlation", "must not be constant");
        return Correlation::table(std::move(samples));
    }
    return Correlation::sine();
}

std::vector<double> default_phases(int taps) {
    if (taps == 2) return {0.0, sim::kPi, 0.5 * sim::kPi, 1.5 * sim::kPi};
    std::vector<double> p;
    for (int k = 0; k < taps; ++k) p.push_back(2.0 * sim::kPi * k / taps);
    return p;
}

}  // namespace

std::vector<SubFrame> CwTofConfig::subframes() const {
    std::vector<SubFrame> out;
    const std::size_t n = tap_phase_rad.size();
    double t = 0.0;
    for (std::size_t f = 0; f < modulation_hz.size(); ++f) {
        std::vector<std::vector<std::size_t>> groups;
        if (sequential) {
            for (std::size_t k = 0; k < n; ++k) groups.push_back({k});
        } else if (taps == 2) {
            for (std::size_t k = 0; k + 1 < n; k += 2) groups.push_back({k, k + 1});
        } else {
            std::vector<std::size_t> all(n);
            for (std::size_t k = 0; k < n; ++k) all[k] = k;
            groups.push_back(all);
        }
        for (auto& g : groups) {
            out.push_back({f, std::move(g), t});
            t += exposure_s[f] + readout_s;
        }
        t += idle_s;
    }
    return out;
}

nlohmann::json CwTofConfig::tof_json(const PixelModel& pixel_model) const {
    nlohmann::json phases = nlohmann::json::array();
    for (double p : tap_phase_rad) phases.push_back(p * 180.0 / sim::kPi);
    nlohmann::json timing = nlohmann::json::array();
    for (const SubFrame& s : subframes()) {
        timing.push_back({{"frequency", s.frequency},
                          {"samples", s.samples},
                          {"start_s", s.start_s},
                          {"exposure_s", exposure_s[s.frequency]}});
    }
    return {
        {"modulation_hz", modulation_hz},
        {"exposure_s", exposure_s},
        {"taps", tap_phase_rad.size()},
        {"pixel_taps", taps},
        {"tap_phase_deg", phases},
        {"waveform", correlation.name()},
        {"modulation_contrast", modulation_contrast},
        {"tap_sequence", sequential ? "sequential" : "simultaneous"},
        {"subframes", timing},
        {"black_level_dn", pixel.black_level_dn},
        {"gain_dn_per_e", pixel.gain_dn_per_e},
        {"adc_max_dn", pixel_model.max_dn()},
        {"emitter_offset_m", {emitter.offset_m.x(), emitter.offset_m.y(), emitter.offset_m.z()}},
        {"emitter", emitter.to_json()},
        {"speed_of_light_m_s", kSpeedOfLight}};
}

CwTofConfig read_cw_tof_config(const sim::Params& block) {
    CwTofConfig c;
    c.camera = read_camera_config(block);
    c.motion = sim::read_motion(block.optional_object("motion"));
    c.emitter = read_tof_emitter(block.optional_object("emitter"), true);
    read_tof_pixel(block, c.emitter.wavelength_nm, c.array, c.pixel);
    c.lens = read_lens(block.optional_object("lens"), c.camera.intrinsics.fx * c.array.pitch_m,
                       kTofFNumber);
    c.modulation_hz =
        number_or_list(block, "modulation_hz", 20e6, Range{0.0, 1e10, true, false}, 0);
    c.exposure_s =
        number_or_list(block, "exposure_s", 1e-3, Range::positive(), c.modulation_hz.size());
    c.taps = static_cast<int>(block.integer("taps", 4, 2, 4));
    const std::size_t samples = c.taps == 2 ? 4 : static_cast<std::size_t>(c.taps);
    if (block.has("tap_phase_deg")) {
        const std::vector<double> deg = block.numbers("tap_phase_deg", samples, Range::any());
        for (double d : deg) c.tap_phase_rad.push_back(sim::radians(d));
        // The first harmonic needs three distinct phases (modulo 360 degrees).
        std::vector<double> wrapped;
        for (double d : deg) {
            const double w = std::fmod(std::fmod(d, 360.0) + 360.0, 360.0);
            const bool seen = std::any_of(wrapped.begin(), wrapped.end(), [&](double v) {
                return std::fabs(v - w) < 1e-9 || std::fabs(std::fabs(v - w) - 360.0) < 1e-9;
            });
            if (!seen) wrapped.push_back(w);
        }
        if (wrapped.size() < 3) {
            block.fail_value("tap_phase_deg", "must hold at least 3 phases distinct modulo 360");
        }
    } else {
        c.tap_phase_rad = default_phases(c.taps);
    }
    c.correlation = read_correlation(block);
    c.modulation_contrast = block.number("modulation_contrast", 0.8, Range{0.0, 1.0, true, false});
    c.sequential = block.choice("tap_sequence", {"simultaneous", "sequential"}, "simultaneous") ==
                   "sequential";
    c.readout_s = block.number("readout_s", 0.0, Range::non_negative());
    c.idle_s = block.number("idle_s", 0.0, Range::non_negative());
    c.render = read_tof_render(block.optional_object("render"));
    if (const auto fpn = block.optional_object("fpn")) {
        c.tap_gain_mismatch = fpn->number("tap_gain_mismatch", 0.0, Range::closed(0.0, 1.0));
        c.tap_offset_mismatch_e = fpn->number("tap_offset_mismatch_e", 0.0, Range::non_negative());
        c.phase_offset_rad =
            sim::radians(fpn->number("phase_offset_deg", 0.0, Range::non_negative()));
        fpn->finish();
    }
    if (const auto transient = block.optional_object("transient")) {
        c.transient_bins = static_cast<int>(transient->integer("bins", 1, 4096));
        c.transient_bin_width_m = transient->number("bin_width_m", Range::positive());
        transient->finish();
    }
    c.ground_truth = block.boolean("ground_truth", true);
    return c;
}

}  // namespace depthsim::sensors
