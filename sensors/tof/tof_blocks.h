#pragma once
// Scene-file blocks every ToF sensor (tof_cw, tof_pulsed) reads alike: the "render"
// block of its transient pass and the "pixel" block of an EMVA 1288 ToF pixel, with
// the ToF defaults (10 um pixels behind an f/1.2 lens, QE 0.35 in NIR only: a
// band-pass filter at the emitter's wavelength).

#include "sensors/pixel/pixel_model.h"
#include "sensors/pixel/sensor_array.h"
#include "sensors/tof/transient.h"
#include "sim/params.h"

#include <optional>

namespace depthsim::sensors {

inline constexpr double kTofPitchM = 10e-6;
inline constexpr double kTofFNumber = 1.2;

/// A ToF sensor's "render" block: samples_per_pixel (4), max_bounces (2; 1 = direct
/// light only), russian_roulette (true), roulette_after (3), pixel_filter ("box").
/// Throws ConfigError.
TransientSettings read_tof_render(const std::optional<sim::Params>& block);

/// The photosites and pixel model of a ToF sensor's "pixel" block (absent: the
/// defaults, which are then recorded in the resolved block so a sidecar lists them).
/// The NIR band's photon energy is that of `emitter_wavelength_nm` unless the block
/// gives band_wavelength_nm. Throws ConfigError.
void read_tof_pixel(const sim::Params& sensor_block, double emitter_wavelength_nm,
                    SensorArray& array, PixelModelParams& pixel);

}  // namespace depthsim::sensors
