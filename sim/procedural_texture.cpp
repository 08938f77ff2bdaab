#include "sim/procedural_texture.h"

#include "sim/rng.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace depthsim::sim {

namespace {

double fade(double s) { return s * s * s * (s * (6.0 * s - 15.0) + 10.0); }

// Lattice coordinates wrap modulo 2^32 (beyond that a texture repeats, at 4e9 cells).
std::uint32_t lattice_word(std::int64_t i) { return static_cast<std::uint32_t>(i); }

double noise_octave(const Vec3d& p, int octave, std::uint64_t seed) {
    const Vec3d cell(std::floor(p.x()), std::floor(p.y()), std::floor(p.z()));
    const Vec3d s = p - cell;
    const Vec3d w(fade(s.x()), fade(s.y()), fade(s.z()));
    const auto i0 = static_cast<std::int64_t>(cell.x());
    const auto j0 = static_cast<std::int64_t>(cell.y());
    const auto k0 = static_cast<std::int64_t>(cell.z());
    double value = 0.0;
    for (int c = 0; c < 8; ++c) {
        const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
        const double weight =
            (di ? w.x() : 1.0 - w.x()) * (dj ? w.y() : 1.0 - w.y()) * (dk ? w.z() : 1.0 - w.z());
        if (weight == 0.0) continue;
        value += weight * lattice_value(seed, octave, i0 + di, j0 + dj, k0 + dk);
    }
    return value;
}

}  // namespace

double lattice_value(std::uint64_t seed, int octave, std::int64_t i, std::int64_t j,
                     std::int64_t k) {
    const std::array<std::uint32_t, 4> counter = {lattice_word(i), lattice_word(j), lattice_word(k),
                                                  static_cast<std::uint32_t>(octave)};
    const std::array<std::uint32_t, 2> key = {static_cast<std::uint32_t>(seed),
                                              static_cast<std::uint32_t>(seed >> 32)};
    const std::array<std::uint32_t, 4> r = philox4x32(counter, key);
    // 53 random bits, as RandomSequence::uniform() takes them.
    const std::uint64_t bits = (static_cast<std::uint64_t>(r[0] >> 5) << 26) | (r[1] >> 6);
    return static_cast<double>(bits) * 0x1.0p-53;
}

double value_noise(const Vec3d& p, double scale, int octaves, double gain, std::uint64_t seed) {
    double sum = 0.0;
    double weights = 0.0;
    double amplitude = 1.0;
    double frequency = 1.0 / scale;
    for (int o = 0; o < octaves; ++o) {
        sum += amplitude * noise_octave(p * frequency, o, seed);
        weights += amplitude;
        amplitude *= gain;
        frequency *= 2.0;
    }
    return std::clamp(sum / weights, 0.0, 1.0);
}

double procedural_value(const ProceduralTexture& texture, const Vec3d& p) {
    if (!p.allFinite()) return 0.0;
    switch (texture.kind) {
        case ProceduralTexture::Kind::kChecker: {
            const double cells = std::floor(p.x() / texture.period) +
                                 std::floor(p.y() / texture.period) +
                                 std::floor(p.z() / texture.period);
            return std::fabs(cells - 2.0 * std::floor(cells / 2.0));
        }
        case ProceduralTexture::Kind::kStripes: {
            const double x = p[texture.axis] / texture.period;
            return x - std::floor(x) < texture.duty ? 1.0 : 0.0;
        }
        case ProceduralTexture::Kind::kValueNoise:
            return value_noise(p, texture.scale, texture.octaves, texture.gain, texture.seed);
        case ProceduralTexture::Kind::kNone:
        default:
            return 0.0;
    }
}

}  // namespace depthsim::sim
