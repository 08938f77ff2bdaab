#pragma once
// Sample points for the Monte Carlo integrals of a render: where in a pixel's
// footprint, where on the aperture, which point of a light, which BSDF direction.
//
// A Sampler gives every (pixel, sample) of one sensor's frame a SampleSequence: a
// sequence of uniform numbers in [0, 1), addressed by dimension. Every value is a
// pure function of (seed, frame, sensor, pixel, sample, dimension) and of the
// sampler's kind, resolution and sample count, so results do not depend on thread
// count, tile order or sharding. The kinds:
//
//   independent  Philox4x32-10 numbers (sim/rng.h): error falls as N^-1/2.
//   stratified   jittered strata: N strata in 1-D, an nx x ny grid (nx ny = N) in 2-D,
//                the strata of each dimension visited in their own random order.
//   sobol        Owen-scrambled Sobol' points (the first two Sobol' dimensions, a
//                (0,2)-sequence), a fresh scramble and sample order per pixel and
//                dimension ("padded", pbrt-v4's PaddedSobolSampler).
//   zsobol       Owen-scrambled Sobol' in Morton order over the image (Ahmed & Wonka,
//                "Screen-space blue-noise diffusion of Monte Carlo sampling error via
//                hierarchical ordering of pixels", SIGGRAPH Asia 2020; pbrt-v4's
//                ZSobolSampler): each pixel's N points are a (0,m,2)-net, and
//                neighbouring pixels' errors are spread apart (blue noise). The default.
//
// Sobol' points stratify every 2-D pair (get2d) and every 1-D value (get1d); on a
// smooth integrand the error of an Owen-scrambled net falls as N^-3/2.
//
// The pixel-footprint and aperture pairs can also be drawn centrally symmetric
// (get2d_symmetric): the second half of a pixel's samples are the first half's point
// reflections through the centre, so an integrand that is linear across the pixel
// (a plane's range, a smooth shading gradient) integrates exactly at any even N.
// Every point is still uniform on its own: the estimate stays unbiased.

#include "sim/rng.h"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace depthsim::sim {

enum class SamplerKind { kIndependent, kStratified, kSobol, kZSobol };

/// The sampler a render uses unless its scene says otherwise.
inline constexpr SamplerKind kDefaultSampler = SamplerKind::kZSobol;

/// "independent", "stratified", "sobol", "zsobol".
std::string_view sampler_name(SamplerKind kind);
/// The kind named `name`; false if there is none.
bool parse_sampler(std::string_view name, SamplerKind& kind);

/// The fixed dimension layout of one camera sample's sequence. A path's dimensions
/// follow kPath, laid out per bounce by the path tracer (sim/path_tracer.h).
namespace sample_dim {
inline constexpr std::uint32_t kPixel = 0;     // 2-D: position in the pixel footprint
inline constexpr std::uint32_t kAperture = 2;  // 2-D: point on the aperture
inline constexpr std::uint32_t kTime = 4;      // 1-D: time within the exposure
inline constexpr std::uint32_t kPath = 5;      // the first path-tracing dimension
}  // namespace sample_dim

class SampleSequence;

/// The sample points of one sensor's frame: `samples_per_pixel` samples for each of
/// width x height pixels.
class Sampler {
  public:
    Sampler(SamplerKind kind, std::uint64_t seed, std::uint32_t frame, std::uint32_t sensor,
            int width, int height, int samples_per_pixel);

    /// Sample `sample` (0 <= sample < samples_per_pixel) of pixel (x, y), at dimension 0.
    SampleSequence sequence(int x, int y, int sample) const;

    SamplerKind kind() const { return m_kind; }
    int samples_per_pixel() const { return m_spp; }

  private:
    friend class SampleSequence;
    SamplerKind m_kind;
    std::uint64_t m_seed;  // the seed hashed with frame and sensor
    std::uint64_t m_rng_seed;
    std::uint32_t m_frame;
    std::uint32_t m_sensor;
    int m_width;
    int m_spp;
    int m_log2_spp;      // ceil(log2(spp)): the sample bits of a Morton index
    int m_base4_digits;  // zsobol: base-4 digits of a Morton index
    // hash(m_seed, dimension) of the first dimensions, which every draw needs.
    static constexpr std::uint32_t kHashedDimensions = 64;
    std::array<std::uint64_t, kHashedDimensions> m_dimension_hash{};
};

/// The uniform numbers of one (pixel, sample), dimension by dimension. get1d uses
/// one dimension, the 2-D calls two.
class SampleSequence {
  public:
    double get1d();
    std::array<double, 2> get2d();
    /// A 2-D pair whose second half of samples mirrors the first through (1/2, 1/2)
    /// (see above); the same as get2d for odd sample counts' last sample.
    std::array<double, 2> get2d_symmetric();
    /// The same as get1d: lets code written for RandomSequence draw from either.
    double uniform() { return get1d(); }
    /// Jumps to a dimension, e.g. to keep a bounce's dimensions where the layout
    /// puts them whatever an earlier bounce drew.
    void skip_to(std::uint32_t dimension) { m_dimension = dimension; }
    std::uint32_t dimension() const { return m_dimension; }

  private:
    friend class Sampler;
    SampleSequence(const Sampler& sampler, int x, int y, int sample);
    // The 2-D point of `sample` among `count` (stratified, independent, sobol).
    std::array<double, 2> draw2d_among(std::uint32_t dimension, std::uint32_t sample,
                                       std::uint32_t count) const;
    std::uint64_t dimension_hash(std::uint32_t dimension) const;
    std::uint64_t seed_hash(std::uint32_t dimension) const;

    const Sampler* m_sampler;
    std::uint64_t m_pixel_key;  // the pixel's index (zsobol: its Morton index)
    std::uint32_t m_pixel;
    std::uint32_t m_sample;
    std::uint32_t m_dimension = 0;
};

}  // namespace depthsim::sim
