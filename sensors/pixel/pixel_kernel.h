#pragma once
// The EMVA 1288 pixel model of pixel_model.h over a run of pixels, in SIMD lanes at any
// level of sim/simd.h with the same bits on each (sim/simd_lanes.h). PixelModel::convert is
// its interface; this header is the kernel's, for pixel_model.cpp.

#include "sim/rng_lanes.h"
#include "sim/simd.h"

#include <cstddef>
#include <cstdint>
#include <span>

namespace depthsim::sensors::pixel_kernel {

/// What is the same for every pixel of one readout.
struct Constants {
    double dark_mean_e = 0.0;  // dark current x exposure
    double full_well_e = 0.0;
    double gain_dn_per_e = 1.0;
    double black_level_dn = 0.0;
    double max_dn = 0.0;
    double read_noise_e = 0.0;
    bool noise = true;
    bool shot_noise = true;
    bool saturation = true;
};

/// Pixels [first, first + signal_e.size()) of one readout: their inputs (the fixed-pattern
/// maps' entries of these pixels) and outputs.
struct Run {
    std::size_t first = 0;
    std::span<const double> signal_e;  // expected photo-electrons
    std::span<const float> prnu;       // gain factors
    std::span<const float> dsnu;       // dark offsets, e-
    std::span<const float> offset_e;   // further fixed offsets, e- (may be empty)
    std::span<std::uint32_t> dn;       // the digital numbers
    std::span<float> electrons_mean;   // the noise-free electrons (may be empty: not wanted)
};

/// Runs the pixel model over `run` at `level`; temporal noise from `stream` (pixel p's
/// block 0 gives its shot-noise and read-noise normals, sim/rng_lanes.h).
void convert(sim::SimdLevel level, const Constants& constants, const sim::LaneStream& stream,
             const Run& run);

}  // namespace depthsim::sensors::pixel_kernel
