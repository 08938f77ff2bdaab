#pragma once
// The EMVA 1288 linear pixel model (EMVA Standard 1288, Release 4.0 "Linear"):
// expected photo-electrons in, digital numbers out, with every term switchable.
//
//   e_signal  = PRNU(x) * mu_e(x)                   (mu_e = eta * photons, from the optics)
//   e_dark    = dark_current_e_s * exposure_s
//   collected = Poisson(e_signal + e_dark)            (or its mean when noise is off)
//   collected = min(collected, full_well_e)           (saturation)
//   e_total   = collected + DSNU(x) + COL(column(x)) + N(0, read_noise_e)
//   DN        = clamp(round(K * e_total + black_level_dn), 0, 2^adc_bits - 1)
//
// PRNU(x) = max(0, 1 + prnu * n1(x)), DSNU(x) = dsnu_e * n2(x), COL(c) = column_fpn_e * n3(c),
// with n1..n3 standard normal, drawn once per pixel (column) from `serial_number`:
// fixed-pattern noise is a property of the device, identical in every frame and
// different between devices. Temporal noise is drawn from (seed, frame, sensor,
// pixel), so frames differ and reruns do not: pixel p's readout r takes all its numbers
// from Philox block (p, r, frame, 0) under the key of (seed, sensor) — the shot- and
// read-noise normals from words 0 and 1, the uniform of an exact Poisson draw from words 2
// and 3. The Poisson deviate is exact below a mean of sim::kPoissonExactBelow (32 e-) and
// the corrected normal approximation above (sim/rng_lanes.h). The model runs in SIMD lanes
// with the same bits at every level (sensors/pixel/pixel_kernel.h).

#include "sim/params.h"
#include "sim/rng.h"
#include "sim/simd.h"

#include <cstdint>
#include <span>
#include <vector>

namespace depthsim::sensors {

struct PixelModelParams {
    double dark_current_e_s = 0.0;    // mean dark electrons per second
    double read_noise_e = 0.0;        // temporal dark noise, e- rms (EMVA sigma_d)
    double dsnu_e = 0.0;              // spatial std of the dark offset, e- (DSNU1288)
    double prnu = 0.0;                // spatial std of the gain, fraction (PRNU1288 / 100)
    double column_fpn_e = 0.0;        // spatial std of a per-column offset, e-
    double full_well_e = 20000.0;     // saturation capacity, e-
    double gain_dn_per_e = 0.25;      // system gain K, DN/e-
    double black_level_dn = 0.0;      // offset added before the ADC, DN
    int adc_bits = 12;                // DN range [0, 2^bits - 1]
    bool noise = true;                // false: expected values (no shot or read noise)
    bool shot_noise = true;           // Poisson statistics of signal and dark electrons
    bool saturation = true;           // clip collected electrons at full_well_e
    std::uint64_t serial_number = 1;  // seed of the fixed-pattern maps
};

/// Reads a "pixel" block's EMVA 1288 keys (see the parameter table in
/// pixel_model.cpp), including the alternative "emva1288" datasheet block.
PixelModelParams read_pixel_model(const sim::Params& block);

/// The random stream a frame's temporal noise comes from. `readout` tells apart
/// several readouts of one frame (a ToF camera's taps).
struct NoiseKey {
    std::uint64_t seed = 0;
    std::uint32_t frame = 0;
    std::uint32_t sensor = 0;
    std::uint32_t readout = 0;
};

/// A readout ready for PixelModel::convert: its exposure, noise stream and SIMD level.
struct PreparedReadout {
    double exposure_s = 0.0;
    sim::RngKey key;
    std::uint32_t frame = 0;
    std::uint32_t readout = 0;
    sim::SimdLevel level = sim::SimdLevel::kScalar;
};

/// One frame's output of the pixel model.
struct PixelReadout {
    std::vector<std::uint32_t> raw_dn;  // digital numbers
    std::vector<float> electrons_mean;  // noise-free expected electrons (before the ADC)
};

class PixelModel {
  public:
    /// Draws the fixed-pattern maps for a width x height sensor.
    PixelModel(const PixelModelParams& params, int width, int height);

    const PixelModelParams& params() const { return m_params; }
    /// Per-pixel dark offset map (e-).
    const std::vector<float>& dsnu_map() const { return m_dsnu; }
    /// Per-pixel gain map (1 = nominal).
    const std::vector<float>& prnu_map() const { return m_prnu; }

    /// Converts expected photo-electrons per pixel (`signal_e`, row-major) collected
    /// during `exposure_s` into DN. Thread-safe; deterministic for a given key.
    PixelReadout read_out(std::span<const double> signal_e, double exposure_s,
                          const NoiseKey& key) const;
    /// read_out() with an extra fixed offset per pixel (e-, e.g. a ToF tap's offset
    /// mismatch), added like the DSNU after the shot noise.
    PixelReadout read_out(std::span<const double> signal_e, double exposure_s, const NoiseKey& key,
                          std::span<const float> offset_e) const;
    /// read_out() at a given SIMD level (every level gives the same bytes).
    PixelReadout read_out(std::span<const double> signal_e, double exposure_s, const NoiseKey& key,
                          std::span<const float> offset_e, sim::SimdLevel level) const;

    /// A readout of `exposure_s` whose noise comes from `key`, for convert(), at `level`.
    PreparedReadout prepare(double exposure_s, const NoiseKey& key, sim::SimdLevel level) const;
    /// What read_out() does, for pixels [first, first + signal_e.size()) only: writes their DN
    /// into `dn` and, if not empty, their noise-free electrons into `electrons_mean`;
    /// `offset_e` (empty, or one per pixel of the run) as in read_out(). The same values as
    /// read_out() gives these pixels; for callers that make their signal in pieces (a ToF
    /// camera's taps, tile by tile). Thread-safe.
    void convert(const PreparedReadout& readout, std::size_t first,
                 std::span<const double> signal_e, std::span<const float> offset_e,
                 std::span<std::uint32_t> dn, std::span<float> electrons_mean = {}) const;

    /// The largest DN the ADC produces.
    std::uint32_t max_dn() const;

  private:
    PixelModelParams m_params;
    int m_width;
    int m_height;
    std::vector<float> m_dsnu;  // e-, includes the column offset
    std::vector<float> m_prnu;  // gain factor
};

}  // namespace depthsim::sensors
