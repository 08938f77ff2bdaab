#include "sim/preview.h"

#include "sim/colormap.h"
#include "sim/error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>

namespace depthsim::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_plane(std::span<const float> plane, int width, int height) {
    DS_CHECK(width > 0 && height > 0, "bad preview size {}x{}", width, height);
    DS_CHECK(plane.size() == static_cast<std::size_t>(width) * height,
             "{} values for a {}x{} preview", plane.size(), width, height);
}

void put(std::vector<std::uint8_t>& rgb, std::size_t pixel, const std::array<std::uint8_t, 3>& c) {
    rgb[3 * pixel + 0] = c[0];
    rgb[3 * pixel + 1] = c[1];
    rgb[3 * pixel + 2] = c[2];
}

}  // namespace

double percentile(std::span<const float> values, double fraction) {
    DS_CHECK(fraction >= 0.0 && fraction <= 1.0, "fraction {} outside [0, 1]", fraction);
    std::vector<float> finite;
    finite.reserve(values.size());
    std::copy_if(values.begin(), values.end(), std::back_inserter(finite),
                 [](float v) { return std::isfinite(v); });
    if (finite.empty()) return kNaN;
    const double position = fraction * static_cast<double>(finite.size() - 1);
    const std::size_t k = static_cast<std::size_t>(position);
    const double frac = position - static_cast<double>(k);
    // nth_element puts the k-th smallest at k and only larger-or-equal values after it, so the
    // (k+1)-th smallest is the minimum of the tail. The result does not depend on input order.
    std::nth_element(finite.begin(), finite.begin() + k, finite.end());
    const double below = finite[k];
    if (frac == 0.0) return below;
    const double above = *std::min_element(finite.begin() + k + 1, finite.end());
    return below + frac * (above - below);
}

double srgb_oetf(double linear) {
    const double v = std::clamp(linear, 0.0, 1.0);  // NaN is not expected here
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

std::uint8_t srgb_encode8(double linear) {
    return static_cast<std::uint8_t>(std::lround(255.0 * srgb_oetf(linear)));
}

std::vector<std::uint8_t> depth_preview(std::span<const float> depth, int width, int height,
                                        float* lo_out, float* hi_out) {
    check_plane(depth, width, height);
    const double lo = percentile(depth, 0.01);
    const double hi = percentile(depth, 0.99);
    if (lo_out) *lo_out = static_cast<float>(lo);
    if (hi_out) *hi_out = static_cast<float>(hi);
    std::vector<std::uint8_t> rgb(3 * depth.size(), 0);
    for (std::size_t i = 0; i < depth.size(); ++i) {
        const float d = depth[i];
        if (!std::isfinite(d)) continue;  // black
        double t = 0.5;
        if (hi > lo) {
            t = std::clamp((d - lo) / (hi - lo), 0.0, 1.0);
        } else if (d != lo) {
            t = d < lo ? 0.0 : 1.0;
        }
        put(rgb, i, turbo(1.0 - t));
    }
    return rgb;
}

std::vector<std::uint8_t> image_preview(std::span<const float> r, std::span<const float> g,
                                        std::span<const float> b, int width, int height) {
    check_plane(r, width, height);
    check_plane(g, width, height);
    check_plane(b, width, height);
    const std::size_t n = r.size();
    const auto finite = [&](std::size_t i) {
        return std::isfinite(r[i]) && std::isfinite(g[i]) && std::isfinite(b[i]);
    };
    std::vector<float> luminance;
    luminance.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        if (finite(i)) {
            luminance.push_back(static_cast<float>(0.2126 * r[i] + 0.7152 * g[i] + 0.0722 * b[i]));
        }
    }
    std::vector<std::uint8_t> rgb(3 * n, 0);
    double reference = percentile(luminance, 0.99);
    if (!(reference > 0.0) && !luminance.empty()) {
        reference = *std::max_element(luminance.begin(), luminance.end());
    }
    if (!(reference > 0.0)) return rgb;  // nothing lit (or nothing finite): black
    const double scale = 0.8 / reference;
    for (std::size_t i = 0; i < n; ++i) {
        if (!finite(i)) continue;
        put(rgb, i,
            {srgb_encode8(scale * r[i]), srgb_encode8(scale * g[i]), srgb_encode8(scale * b[i])});
    }
    return rgb;
}

std::vector<std::uint8_t> error_preview(std::span<const float> signed_error, int width, int height,
                                        float limit) {
    check_plane(signed_error, width, height);
    DS_CHECK(std::isfinite(limit) && limit > 0.0f, "error limit must be finite and > 0, got {}",
             limit);
    std::vector<std::uint8_t> rgb(3 * signed_error.size(), 0);
    for (std::size_t i = 0; i < signed_error.size(); ++i) {
        const float e = signed_error[i];
        if (!std::isfinite(e)) continue;  // black
        put(rgb, i, diverging(static_cast<double>(e) / limit));
    }
    return rgb;
}

std::vector<std::uint8_t> raw_preview(std::span<const std::uint32_t> raw, int width, int height,
                                      double max_dn) {
    DS_CHECK(raw.size() == static_cast<std::size_t>(width) * height && max_dn > 0.0,
             "{} values for {}x{}, max {}", raw.size(), width, height, max_dn);
    std::vector<std::uint8_t> rgb(raw.size() * 3);
    for (std::size_t i = 0; i < raw.size(); ++i) {
        const std::uint8_t v = srgb_encode8(std::min(1.0, raw[i] / max_dn));
        rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = v;
    }
    return rgb;
}

}  // namespace depthsim::sim
