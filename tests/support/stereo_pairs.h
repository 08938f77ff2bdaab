#pragma once
// Synthetic rectified stereo pairs with exactly known disparity, for the stereo tests and the
// benchmark. Textures are continuous functions of the left image's coordinates (value noise:
// smoothstep-interpolated lattice values at several octaves), sampled at pixel centres, so a
// right image shifted by any real disparity is an exact resampling, not an interpolation.
//
// Scene: a background plane at disparity `background`, a foreground rectangle [x0, x1) x
// [y0, y1) of the left image at disparity `foreground` (> background) with its own texture,
// and optionally a textureless (constant grey) square on the background.

#include "estimators/stereo/cost_volume.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace depthsim::testing {

/// Value noise in [0, 1]: lattice values from an integer hash, smoothstep-interpolated.
inline double lattice(std::int64_t i, std::int64_t j, std::uint32_t seed) {
    std::uint64_t h = static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull ^
                      static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4Full ^ seed;
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
    return static_cast<double>(h >> 11) / 9007199254740992.0;
}

inline double value_noise(double x, double y, std::uint32_t seed) {
    const double fx = std::floor(x), fy = std::floor(y);
    const double tx = x - fx, ty = y - fy;
    const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
    const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy);
    const double a = lattice(i, j, seed), b = lattice(i + 1, j, seed);
    const double c = lattice(i, j + 1, seed), d = lattice(i + 1, j + 1, seed);
    return (a + (b - a) * sx) * (1 - sy) + (c + (d - c) * sx) * sy;
}

/// A texture in grey levels 20 .. 235: octaves of 2, 4 and 8 px lattice spacing.
inline double texture(double x, double y, std::uint32_t seed) {
    const double v = 0.5 * value_noise(x / 2.0, y / 2.0, seed) +
                     0.3 * value_noise(x / 4.0, y / 4.0, seed + 1) +
                     0.2 * value_noise(x / 8.0, y / 8.0, seed + 2);
    return 20.0 + 215.0 * v;
}

struct Rect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool contains(double x, double y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

struct PairSpec {
    int width = 160;
    int height = 120;
    double background = 8.0;    ///< px
    double foreground = 0.0;    ///< px; 0 = no foreground
    Rect box{60, 30, 110, 90};  ///< foreground in the left image
    Rect flat{0, 0, 0, 0};      ///< textureless square on the background (empty: none)
    std::uint32_t seed = 7;
};

struct StereoPair {
    estimators::stereo::GreyImage left, right;
    std::vector<float> truth;   ///< left disparity, px
    std::vector<float> nonocc;  ///< 1 where the left pixel is visible in the right image
};

inline double background_value(const PairSpec& s, double x, double y) {
    if (s.flat.contains(x, y)) return 128.0;
    return texture(x, y, s.seed);
}

/// The pair of `spec`; pixel centres at integer coordinates.
inline StereoPair make_pair(const PairSpec& s) {
    StereoPair p;
    p.left = {s.width, s.height, std::vector<float>(static_cast<std::size_t>(s.width) * s.height)};
    p.right = p.left;
    p.truth.resize(p.left.pixels.size());
    p.nonocc.resize(p.left.pixels.size());
    const bool fg = s.foreground > 0.0;
    for (int y = 0; y < s.height; ++y) {
        for (int x = 0; x < s.width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * s.width + x;
            const bool in_box = fg && s.box.contains(x, y);
            p.left.pixels[i] = static_cast<float>(in_box ? texture(x, y, s.seed + 100)
                                                         : background_value(s, x, y));
            // Right pixel x' shows the foreground point x' + d_fg if that is in the box.
            const double xf = x + s.foreground;
            p.right.pixels[i] = static_cast<float>(fg && s.box.contains(xf, y)
                                                       ? texture(xf, y, s.seed + 100)
                                                       : background_value(s, x + s.background, y));
            const double d = in_box ? s.foreground : s.background;
            p.truth[i] = static_cast<float>(d);
            const double xr = x - d;  // where this point is in the right image
            const bool hidden = !in_box && fg && s.box.contains(xr + s.foreground, y);
            p.nonocc[i] = (xr >= 0.0 && !hidden) ? 1.0f : 0.0f;
        }
    }
    return p;
}

}  // namespace depthsim::testing

namespace depthsim::testing {

/// The image rounded to 8-bit grey levels (what a PNG pair holds).
inline estimators::stereo::GreyImage quantise8(estimators::stereo::GreyImage image) {
    for (float& v : image.pixels) v = std::round(std::fmin(std::fmax(v, 0.0f), 255.0f));
    return image;
}

/// The fraction of pixels in `mask` (> 0.5) whose disparity is within `tolerance` of truth
/// (invalid = not within), ignoring a border of `margin` px.
inline double fraction_within(const std::vector<float>& d, const StereoPair& p, double tolerance,
                              int margin, bool use_mask = true) {
    std::size_t n = 0, good = 0;
    const int w = p.left.width, h = p.left.height;
    for (int y = margin; y < h - margin; ++y) {
        for (int x = margin; x < w - margin; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * w + x;
            if (use_mask && !(p.nonocc[i] > 0.5f)) continue;
            ++n;
            good += std::isfinite(d[i]) && std::abs(d[i] - p.truth[i]) <= tolerance ? 1 : 0;
        }
    }
    return n == 0 ? 0.0 : static_cast<double>(good) / n;
}

}  // namespace depthsim::testing

namespace depthsim::testing {

/// Adds uniform noise in [-amplitude, amplitude] grey levels, a pure function of (pixel, seed).
inline void add_noise(estimators::stereo::GreyImage& image, double amplitude, std::uint32_t seed) {
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            image.pixels[static_cast<std::size_t>(y) * image.width + x] +=
                static_cast<float>(amplitude * (2.0 * lattice(x, y, seed) - 1.0));
        }
    }
}

}  // namespace depthsim::testing
