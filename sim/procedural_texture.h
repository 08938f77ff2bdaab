#pragma once
// Procedural textures evaluated analytically at each surface point (never baked
// into an image): checker, stripes and lattice value noise. Each gives a pattern
// value t in [0, 1] that mixes two base colours (and optionally two roughnesses
// and two NIR reflectances): value = (1 - t) * first + t * second.
//
// Coordinates: "uv" space uses the surface's TEXCOORD_0 (u, v) as (x, y), z = 0
// (glTF convention, dimensionless); "object" and "world" space use the surface
// point in the instance's object frame or in the world frame, in metres.

#include "sim/math.h"

#include <cstdint>

namespace depthsim::sim {

enum class TextureSpace { kUv, kObject, kWorld };

struct ProceduralTexture {
    enum class Kind { kNone, kChecker, kStripes, kValueNoise };
    Kind kind = Kind::kNone;
    TextureSpace space = TextureSpace::kUv;
    Vec3d color0{0.1, 0.1, 0.1};  // linear RGB where t = 0
    Vec3d color1{0.9, 0.9, 0.9};  // linear RGB where t = 1
    bool mix_roughness = false;
    Vec2d roughness{0.5, 0.5};  // at t = 0 and t = 1, if mix_roughness
    bool mix_nir = false;
    Vec2d nir_reflectance{0.5, 0.5};  // at t = 0 and t = 1, if mix_nir
    /// Checker cell side and stripe period (uv units, or metres in object/world space).
    double period = 0.1;
    /// Stripes: the coordinate (0 = x/u, 1 = y/v, 2 = z) across which they alternate.
    int axis = 0;
    /// Stripes: fraction of each period, from its start, where t = 1; in (0, 1).
    double duty = 0.5;
    /// Value noise: lattice spacing of the first octave (uv units or metres).
    double scale = 0.05;
    int octaves = 4;         // 1..16; octave k has spacing scale / 2^k
    double gain = 0.5;       // amplitude ratio of successive octaves, (0, 1]
    std::uint64_t seed = 0;  // lattice values are a pure function of (seed, octave, cell)
    bool active() const { return kind != Kind::kNone; }
};

/// The pattern value t in [0, 1] at texture-space point `p` (see above). Checker:
/// t = (floor(x/p) + floor(y/p) + floor(z/p)) mod 2. Stripes: t = 1 where
/// frac(p_axis / period) < duty, else 0. Value noise: see value_noise(). A
/// non-finite point (a mesh without texture coordinates) gives t = 0.
double procedural_value(const ProceduralTexture& texture, const Vec3d& p);

/// The random value in [0, 1) at integer lattice point (i, j, k) of octave `octave`:
/// one Philox4x32-10 block keyed by `seed` (sim/rng.h), so it depends on nothing else.
double lattice_value(std::uint64_t seed, int octave, std::int64_t i, std::int64_t j,
                     std::int64_t k);

/// Fractal value noise in [0, 1]: sum over octaves o < `octaves` of gain^o * n_o(p * 2^o /
/// scale), divided by the sum of the weights, where n_o trilinearly interpolates the
/// lattice values of octave o with the quintic fade 6s^5 - 15s^4 + 10s^3 (Perlin 2002),
/// so n_o equals lattice_value() at lattice points and is C2 between them.
double value_noise(const Vec3d& p, double scale, int octaves, double gain, std::uint64_t seed);

}  // namespace depthsim::sim
