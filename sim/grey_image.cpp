#include "sim/grey_image.h"

#include "sim/error.h"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace depthsim::sim {

namespace {

bool same(float a, float b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// The first pixel whose colour samples (R, G, B at offsets 0..2) are not all equal.
void check_equal_rgb(const ImageF& image, const std::string& file) {
    const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
    const std::size_t c = static_cast<std::size_t>(image.channels);
    for (std::size_t i = 0; i < n; ++i) {
        const float* p = &image.pixels[i * c];
        if (same(p[0], p[1]) && same(p[0], p[2])) continue;
        throw ConfigError(
            file, "",
            fmt::format("expected a grey image stored as {} with R = G = B at every pixel, found "
                        "R {}, G {}, B {} at pixel ({}, {}) (x, y from the top left)",
                        c == 3 ? "RGB" : "RGBA", p[0], p[1], p[2], i % image.width,
                        i / image.width));
    }
}

// The first pixel whose alpha (the last channel) is not opaque.
void check_opaque(const ImageF& image, const std::string& file) {
    const double opaque = opaque_alpha(image);
    const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
    const std::size_t c = static_cast<std::size_t>(image.channels);
    for (std::size_t i = 0; i < n; ++i) {
        const float a = image.pixels[i * c + c - 1];
        if (a == static_cast<float>(opaque)) continue;
        throw ConfigError(
            file, "",
            fmt::format("alpha (channel {}) must be opaque ({}) at every pixel to read the image "
                        "as grey, found {} at pixel ({}, {}) (x, y from the top left); "
                        "transparency has no agreed meaning in a map (remove the alpha channel)",
                        c, opaque, a, i % image.width, i / image.width));
    }
}

}  // namespace

double opaque_alpha(const ImageF& image) {
    if (image.is_float) return 1.0;
    return image.bits >= 32 ? 4294967295.0 : std::ldexp(1.0, image.bits) - 1.0;
}

ImageF grey_from_image(ImageF image, const std::string& file) {
    const int c = image.channels;
    if (c == 1) return image;
    if (c < 1 || c > 4) {
        throw ConfigError(file, "",
                          fmt::format("expected a grey image (1 channel; or grey + alpha, RGB or "
                                      "RGBA with R = G = B), got {} channels",
                                      c));
    }
    if (c == 2 || c == 4) check_opaque(image, file);
    if (c >= 3) check_equal_rgb(image, file);
    const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
    for (std::size_t i = 0; i < n; ++i) image.pixels[i] = image.pixels[i * c];
    image.pixels.resize(n);
    image.channels = 1;
    return image;
}

}  // namespace depthsim::sim
