#pragma once
// The photosites of an image sensor, between the optics and the EMVA 1288 pixel
// model: pitch and fill factor, the colour filter array, and the quantum
// efficiency per spectral band under each filter colour. Turns the optical power
// on a pixel into expected photo-electrons:
//
//   electrons = sum over bands b of  P_b * exposure_s * fill_factor * QE_b(filter)
//                                    * wavelength_b / (h c)
//
// (the photon count of power P_b at the band's centre wavelength).

#include "sim/params.h"
#include "sim/spectrum.h"

#include <nlohmann/json.hpp>

#include <array>

namespace depthsim::sensors {

enum class ColorFilter { kMono, kRggb, kBggr, kGrbg, kGbrg };

struct SensorArray {
    double pitch_m = 3.45e-6;  // pixel pitch across rows (m)
    double fill_factor = 1.0;  // light-sensitive share of the pixel area
    ColorFilter color_filter = ColorFilter::kMono;
    /// QE per band (R, G, B, NIR) of a pixel under a red, green and blue filter;
    /// a monochrome sensor uses the first.
    std::array<sim::Spectrum, 3> quantum_efficiency = {sim::make_spectrum(0.55, 0.65, 0.50, 0.25),
                                                       sim::make_spectrum(0.08, 0.60, 0.10, 0.25),
                                                       sim::make_spectrum(0.03, 0.12, 0.48, 0.25)};
    sim::Spectrum wavelength_m = sim::make_spectrum(610e-9, 540e-9, 465e-9, 850e-9);

    /// The filter over pixel (x, y): 0 red, 1 green, 2 blue (0 for mono).
    int filter_at(int x, int y) const;
    /// Photo-electrons per joule per band at pixel (x, y) (QE / photon energy).
    sim::Spectrum electrons_per_joule(int x, int y) const;
    /// The resolved block for sidecars.
    nlohmann::json to_json() const;
};

/// Reads the photosite keys of a "pixel" block (pitch_m, fill_factor, color_filter,
/// quantum_efficiency, band_wavelength_nm); the EMVA keys are read by
/// read_pixel_model. `defaults` supplies the pitch, fill factor, and the monochrome QE
/// and band wavelengths of keys the block leaves out. Throws ConfigError.
SensorArray read_sensor_array(const sim::Params& block, const SensorArray& defaults = {});

/// Name of a colour filter pattern ("mono", "RGGB", ...).
const char* color_filter_name(ColorFilter cfa);

}  // namespace depthsim::sensors
