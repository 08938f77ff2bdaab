#pragma once
// Counter-based random numbers (Philox4x32-10, Salmon et al., "Parallel random
// numbers: as easy as 1, 2, 3", SC 2011). Every draw is a pure function of
// (seed, frame, stream, pixel, sample, dimension), so results do not depend on
// thread count, tile order or sharding. A "stream" separates independent uses
// within one frame: the sensor's index in the scene and what the numbers are for.

#include <array>
#include <cstdint>

namespace depthsim::sim {

/// One Philox4x32-10 block: 4 random 32-bit words from a 128-bit counter and a
/// 64-bit key.
std::array<std::uint32_t, 4> philox4x32(std::array<std::uint32_t, 4> counter,
                                        std::array<std::uint32_t, 2> key);

/// What a stream of random numbers is used for; part of the key so different uses
/// never share numbers.
enum class RngPurpose : std::uint32_t {
    kPixelSamples = 1,  // positions in the pixel footprint, aperture, light sampling
    kPathTracing = 2,   // BSDF sampling, Russian roulette
    kSensorNoise = 3,   // shot and read noise, per frame
    kFixedPattern = 4,  // per-pixel fixed-pattern maps, drawn once per serial number
    kClock = 5,         // a sensor's trigger jitter, per frame
};

/// The Philox key of one (seed, sensor, purpose): the seed mixed with the stream by one
/// Philox block, so that nearby seeds and streams give unrelated keys.
struct RngKey {
    std::array<std::uint32_t, 2> words{};
};
/// The key RandomSequence(seed, frame, sensor, purpose, ...) uses.
RngKey rng_key(std::uint64_t seed, std::uint32_t sensor, RngPurpose purpose);

/// The random sequence of one (pixel, sample) in one frame of one sensor. Draws
/// advance a dimension counter; draw k is the same whoever asks and when. Block b of
/// the sequence (dimensions 4b .. 4b + 3) is philox4x32((pixel, sample, frame, b), key).
class RandomSequence {
  public:
    RandomSequence(std::uint64_t seed, std::uint32_t frame, std::uint32_t sensor,
                   RngPurpose purpose, std::uint32_t pixel, std::uint32_t sample);
    /// The same sequence from its key, computed once (rng_key) for many pixels.
    RandomSequence(const RngKey& key, std::uint32_t frame, std::uint32_t pixel,
                   std::uint32_t sample);

    /// Uniform double in [0, 1) with 53 random bits.
    double uniform() {
        const std::uint64_t hi = next_word() >> 5;  // 27 bits
        const std::uint64_t lo = next_word() >> 6;  // 26 bits
        return static_cast<double>((hi << 26) | lo) * 0x1.0p-53;
    }
    /// Uniform float-precision value in [0, 1) with 32 random bits, as double.
    double uniform32();
    /// Standard normal deviate (Box–Muller on two uniforms).
    double normal();
    /// Poisson deviate with the given mean (>= 0): inversion for small means,
    /// the PTRS transformed rejection method (Hörmann 1993) for mean >= 10.
    std::uint64_t poisson(double mean);
    /// Jumps to a given dimension, e.g. to keep later dimensions stable when an
    /// earlier use draws a variable count.
    void skip_to(std::uint32_t dimension);

  private:
    // Inline: the samplers draw a few numbers per pixel and path.
    std::uint32_t next_word() {
        if (m_used == 4) refill();
        return m_block[m_used++];
    }
    void refill();

    std::array<std::uint32_t, 2> m_key;
    std::array<std::uint32_t, 4> m_counter;
    std::array<std::uint32_t, 4> m_block{};
    std::uint32_t m_used = 4;  // words of m_block already consumed
};

}  // namespace depthsim::sim
