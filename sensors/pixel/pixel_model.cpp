// The EMVA 1288 pixel model. Keys of a sensor's "pixel" block read here:
//
// | key              | type  | unit  | default | range    | meaning                          |
// |------------------|-------|-------|---------|----------|----------------------------------|
// | dark_current_e_s | num   | e-/s  | 0       | >= 0     | mean dark current                |
// | read_noise_e     | num   | e-    | 0       | >= 0     | temporal dark noise (rms)        |
// | dsnu_e           | num   | e-    | 0       | >= 0     | spatial std of the dark offset   |
// | prnu             | num   | 1     | 0       | [0, 1]   | spatial std of the gain          |
// | column_fpn_e     | num   | e-    | 0       | >= 0     | spatial std of column offsets    |
// | full_well_e      | num   | e-    | 20000   | > 0      | saturation capacity              |
// | gain_dn_per_e    | num   | DN/e- | 0.25    | > 0      | system gain K                    |
// | black_level_dn   | num   | DN    | 0       | >= 0     | offset before the ADC            |
// | adc_bits         | int   | bit   | 12      | 1..32    | output range [0, 2^bits - 1]     |
// | noise            | bool  |       | true    |          | false: expected values           |
// | shot_noise       | bool  |       | true    |          | Poisson signal and dark charge   |
// | saturation       | bool  |       | true    |          | clip charge at full_well_e       |
// | serial_number    | int   |       | 1       | >= 0     | seed of the fixed-pattern maps   |
// | emva1288         | obj   |       | absent  |          | datasheet values, mapped below   |
//
// "emva1288" takes the fields of an EMVA 1288 report instead of the keys above:
//   system_gain_dn_per_e -> gain_dn_per_e,   temporal_dark_noise_e -> read_noise_e,
//   saturation_capacity_e -> full_well_e,    dark_current_e_s -> dark_current_e_s,
//   dsnu1288_e -> dsnu_e,                    prnu1288_percent -> prnu = value / 100.
// (The report's quantum efficiency is read by the camera, with the optics.) A key
// may be given directly or through "emva1288", not both.

#include "sensors/pixel/pixel_model.h"

#include "sensors/pixel/pixel_kernel.h"
#include "sim/error.h"
#include "sim/parallel.h"
#include "sim/rng.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace depthsim::sensors {

using sim::Range;

namespace {

struct DatasheetField {
    const char* report_key;
    const char* our_key;
    double scale;
};

constexpr DatasheetField kDatasheet[] = {
    {"system_gain_dn_per_e", "gain_dn_per_e", 1.0},
    {"temporal_dark_noise_e", "read_noise_e", 1.0},
    {"saturation_capacity_e", "full_well_e", 1.0},
    {"dark_current_e_s", "dark_current_e_s", 1.0},
    {"dsnu1288_e", "dsnu_e", 1.0},
    {"prnu1288_percent", "prnu", 0.01},
};

// A value from the block itself or, mapped, from its "emva1288" datasheet block.
double read_value(const sim::Params& block, const std::optional<sim::Params>& datasheet,
                  const char* key, double fallback, Range range) {
    if (datasheet) {
        for (const DatasheetField& f : kDatasheet) {
            if (std::string_view(f.our_key) != key || !datasheet->has(f.report_key)) continue;
            if (block.has(key)) {
                block.fail(key, fmt::format("given twice: here and as emva1288/{}", f.report_key));
            }
            const Range report_range{range.lo / f.scale, range.hi / f.scale, range.lo_open,
                                     range.hi_open};
            const double value = datasheet->number(f.report_key, report_range) * f.scale;
            block.record(key, value);
            return value;
        }
    }
    return block.number(key, fallback, range);
}

}  // namespace

PixelModelParams read_pixel_model(const sim::Params& block) {
    PixelModelParams p;
    const std::optional<sim::Params> datasheet = block.optional_object("emva1288");
    const auto value = [&](const char* key, double fallback, Range range) {
        return read_value(block, datasheet, key, fallback, range);
    };
    p.dark_current_e_s = value("dark_current_e_s", p.dark_current_e_s, Range::non_negative());
    p.read_noise_e = value("read_noise_e", p.read_noise_e, Range::non_negative());
    p.dsnu_e = value("dsnu_e", p.dsnu_e, Range::non_negative());
    p.prnu = value("prnu", p.prnu, Range::closed(0.0, 1.0));
    p.column_fpn_e = value("column_fpn_e", p.column_fpn_e, Range::non_negative());
    p.full_well_e = value("full_well_e", p.full_well_e, Range::positive());
    p.gain_dn_per_e = value("gain_dn_per_e", p.gain_dn_per_e, Range::positive());
    p.black_level_dn = value("black_level_dn", p.black_level_dn, Range::non_negative());
    p.adc_bits = static_cast<int>(block.integer("adc_bits", p.adc_bits, 1, 32));
    p.noise = block.boolean("noise", p.noise);
    p.shot_noise = block.boolean("shot_noise", p.shot_noise);
    p.saturation = block.boolean("saturation", p.saturation);
    p.serial_number = static_cast<std::uint64_t>(
        block.integer("serial_number", 1, 0, std::numeric_limits<std::int64_t>::max()));
    if (datasheet) datasheet->finish();
    return p;
}

PixelModel::PixelModel(const PixelModelParams& params, int width, int height)
    : m_params(params), m_width(width), m_height(height) {
    DS_CHECK(width > 0 && height > 0, "{}x{}", width, height);
    const std::size_t n = static_cast<std::size_t>(width) * height;
    m_dsnu.assign(n, 0.0f);
    m_prnu.assign(n, 1.0f);
    // Column offsets come from stream "pixel = column index" with sample 1, so they
    // never share numbers with the per-pixel maps (sample 0).
    std::vector<double> column(static_cast<std::size_t>(width), 0.0);
    if (params.column_fpn_e > 0.0) {
        for (int c = 0; c < width; ++c) {
            sim::RandomSequence rng(params.serial_number, 0, 0, sim::RngPurpose::kFixedPattern,
                                    static_cast<std::uint32_t>(c), 1);
            column[c] = params.column_fpn_e * rng.normal();
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        sim::RandomSequence rng(params.serial_number, 0, 0, sim::RngPurpose::kFixedPattern,
                                static_cast<std::uint32_t>(i), 0);
        const double gain_deviate = rng.normal();
        const double offset_deviate = rng.normal();
        m_prnu[i] = static_cast<float>(std::max(0.0, 1.0 + params.prnu * gain_deviate));
        m_dsnu[i] = static_cast<float>(params.dsnu_e * offset_deviate + column[i % width]);
    }
}

std::uint32_t PixelModel::max_dn() const {
    return m_params.adc_bits >= 32 ? std::numeric_limits<std::uint32_t>::max()
                                   : (std::uint32_t{1} << m_params.adc_bits) - 1u;
}

PixelReadout PixelModel::read_out(std::span<const double> signal_e, double exposure_s,
                                  const NoiseKey& key) const {
    return read_out(signal_e, exposure_s, key, {});
}

PixelReadout PixelModel::read_out(std::span<const double> signal_e, double exposure_s,
                                  const NoiseKey& key, std::span<const float> offset_e) const {
    return read_out(signal_e, exposure_s, key, offset_e, sim::simd_level());
}

PixelReadout PixelModel::read_out(std::span<const double> signal_e, double exposure_s,
                                  const NoiseKey& key, std::span<const float> offset_e,
                                  sim::SimdLevel level) const {
    const std::size_t n = static_cast<std::size_t>(m_width) * m_height;
    DS_CHECK(offset_e.empty() || offset_e.size() == n, "{} offsets for {} pixels", offset_e.size(),
             n);
    DS_CHECK(signal_e.size() == n, "{} values for {} pixels", signal_e.size(), n);
    PixelReadout out;
    out.raw_dn.resize(n);
    out.electrons_mean.resize(n);
    const PreparedReadout readout = prepare(exposure_s, key, level);
    sim::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          const std::size_t count = r.end() - r.begin();
                          convert(readout, r.begin(), signal_e.subspan(r.begin(), count),
                                  offset_e.empty() ? offset_e : offset_e.subspan(r.begin(), count),
                                  std::span(out.raw_dn).subspan(r.begin(), count),
                                  std::span(out.electrons_mean).subspan(r.begin(), count));
                      });
    return out;
}

PreparedReadout PixelModel::prepare(double exposure_s, const NoiseKey& key,
                                    sim::SimdLevel level) const {
    sim::require_simd_level(level);
    return PreparedReadout{exposure_s,
                           sim::rng_key(key.seed, key.sensor, sim::RngPurpose::kSensorNoise),
                           key.frame, key.readout, level};
}

void PixelModel::convert(const PreparedReadout& readout, std::size_t first,
                         std::span<const double> signal_e, std::span<const float> offset_e,
                         std::span<std::uint32_t> dn, std::span<float> electrons_mean) const {
    const std::size_t n = signal_e.size();
    DS_CHECK(first + n <= m_prnu.size(), "pixels [{}, {}) of {}", first, first + n, m_prnu.size());
    const PixelModelParams& p = m_params;
    const pixel_kernel::Constants constants{p.dark_current_e_s * readout.exposure_s,
                                            p.full_well_e,
                                            p.gain_dn_per_e,
                                            p.black_level_dn,
                                            static_cast<double>(max_dn()),
                                            p.read_noise_e,
                                            p.noise,
                                            p.shot_noise,
                                            p.saturation};
    pixel_kernel::convert(readout.level, constants,
                          sim::LaneStream{readout.key, readout.frame, readout.readout},
                          {first, signal_e, std::span(m_prnu).subspan(first, n),
                           std::span(m_dsnu).subspan(first, n), offset_e, dn, electrons_mean});
}

}  // namespace depthsim::sensors
