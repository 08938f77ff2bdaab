// The photosite array. Keys of a sensor's "pixel" block read here (the EMVA 1288
// keys are in pixel_model.cpp):
//
// | key                | type   | unit | default        | meaning                              |
// |--------------------|--------|------|----------------|--------------------------------------|
// | pitch_m            | number | m    | 3.45e-6        | > 0, pixel pitch across rows         |
// | fill_factor        | number | 1    | 1              | (0, 1], sensitive share of the pixel |
// | color_filter       | string |      | "mono"         | mono, RGGB, BGGR, GRBG, GBRG         |
// | quantum_efficiency | object |      | see below      | per band R, G, B, NIR in [0, 1]      |
// | band_wavelength_nm | object | nm   | 610/540/465/850| band centres for photon energy       |
//
// quantum_efficiency: for "mono", a number (all bands) or {"R", "G", "B", "NIR"};
// for a Bayer pattern, {"R": [qR, qG, qB, qNIR], "G": [...], "B": [...]}: the QE in
// each band of a pixel under the red, green and blue filter. The defaults are
// typical of a front-illuminated CMOS sensor without an IR-cut filter (silicon's
// response at 850 nm is about a third of its visible peak); set the NIR entries to
// 0 to model an IR-cut filter.

#include "sensors/pixel/sensor_array.h"

#include <fmt/format.h>

namespace depthsim::sensors {

using sim::Range;
using sim::Spectrum;

namespace {

constexpr double kPlanck = 6.62607015e-34;  // J s (exact, SI 2019)

Spectrum band_values(const sim::Params& block, const char* key, const Spectrum& fallback,
                     Range range) {
    const auto object = block.optional_object(key);
    if (!object) {
        block.record(
            key,
            {{"R", fallback[0]}, {"G", fallback[1]}, {"B", fallback[2]}, {"NIR", fallback[3]}});
        return fallback;
    }
    Spectrum out;
    for (int b = 0; b < sim::kBandCount; ++b) {
        out[b] = object->number(std::string(sim::kBandNames[b]), fallback[b], range);
    }
    object->finish();
    return out;
}

Spectrum qe_array(const sim::Params& block, const char* key) {
    const std::vector<double> v = block.numbers(key, 4, Range::closed(0.0, 1.0));
    return sim::make_spectrum(v[0], v[1], v[2], v[3]);
}

}  // namespace

const char* color_filter_name(ColorFilter cfa) {
    switch (cfa) {
        case ColorFilter::kMono:
            return "mono";
        case ColorFilter::kRggb:
            return "RGGB";
        case ColorFilter::kBggr:
            return "BGGR";
        case ColorFilter::kGrbg:
            return "GRBG";
        case ColorFilter::kGbrg:
            return "GBRG";
    }
    return "mono";
}

int SensorArray::filter_at(int x, int y) const {
    // Each pattern names the 2x2 cell row by row: top-left, top-right, bottom-left, bottom-right.
    static constexpr int kCells[5][4] = {
        {0, 0, 0, 0}, {0, 1, 1, 2}, {2, 1, 1, 0}, {1, 0, 2, 1}, {1, 2, 0, 1}};
    return kCells[static_cast<int>(color_filter)][(y & 1) * 2 + (x & 1)];
}

Spectrum SensorArray::electrons_per_joule(int x, int y) const {
    const Spectrum photon_energy_j = (kPlanck * sim::kSpeedOfLight) / wavelength_m;
    return quantum_efficiency[filter_at(x, y)] / photon_energy_j;
}

nlohmann::json SensorArray::to_json() const {
    nlohmann::json qe = nlohmann::json::object();
    const char* filters[3] = {"R", "G", "B"};
    for (int f = 0; f < (color_filter == ColorFilter::kMono ? 1 : 3); ++f) {
        qe[color_filter == ColorFilter::kMono ? "mono" : filters[f]] = {
            quantum_efficiency[f][0], quantum_efficiency[f][1], quantum_efficiency[f][2],
            quantum_efficiency[f][3]};
    }
    return {{"pitch_m", pitch_m},
            {"fill_factor", fill_factor},
            {"color_filter", color_filter_name(color_filter)},
            {"quantum_efficiency", qe},
            {"band_wavelength_nm",
             {wavelength_m[0] * 1e9, wavelength_m[1] * 1e9, wavelength_m[2] * 1e9,
              wavelength_m[3] * 1e9}}};
}

SensorArray read_sensor_array(const sim::Params& block, const SensorArray& defaults) {
    SensorArray a = defaults;
    a.pitch_m = block.number("pitch_m", a.pitch_m, Range::positive());
    a.fill_factor = block.number("fill_factor", 1.0, Range{0.0, 1.0, true, false});
    const std::string cfa =
        block.choice("color_filter", {"mono", "RGGB", "BGGR", "GRBG", "GBRG"}, "mono");
    a.color_filter = cfa == "RGGB"   ? ColorFilter::kRggb
                     : cfa == "BGGR" ? ColorFilter::kBggr
                     : cfa == "GRBG" ? ColorFilter::kGrbg
                     : cfa == "GBRG" ? ColorFilter::kGbrg
                                     : ColorFilter::kMono;
    if (a.color_filter == ColorFilter::kMono) {
        const Spectrum fallback = defaults.quantum_efficiency[0];
        if (block.has("quantum_efficiency") && block.raw("quantum_efficiency").is_number()) {
            a.quantum_efficiency[0] =
                Spectrum::Constant(block.number("quantum_efficiency", Range::closed(0.0, 1.0)));
        } else {
            a.quantum_efficiency[0] =
                band_values(block, "quantum_efficiency", fallback, Range::closed(0.0, 1.0));
        }
    } else {
        const std::array<Spectrum, 3> fallback = {sim::make_spectrum(0.50, 0.06, 0.02, 0.25),
                                                  sim::make_spectrum(0.08, 0.60, 0.10, 0.25),
                                                  sim::make_spectrum(0.03, 0.12, 0.48, 0.25)};
        a.quantum_efficiency = fallback;
        if (const auto qe = block.optional_object("quantum_efficiency")) {
            const char* filters[3] = {"R", "G", "B"};
            for (int f = 0; f < 3; ++f) {
                if (qe->has(filters[f])) a.quantum_efficiency[f] = qe_array(*qe, filters[f]);
            }
            qe->finish();
        }
    }
    const Spectrum nm = band_values(block, "band_wavelength_nm", defaults.wavelength_m * 1e9,
                                    Range::closed(200.0, 2000.0));
    a.wavelength_m = nm * 1e-9;
    return a;
}

}  // namespace depthsim::sensors
