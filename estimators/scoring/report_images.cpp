#include "estimators/scoring/report_images.h"

#include "sim/colormap.h"
#include "sim/error.h"
#include "sim/preview.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace depthsim::estimators::scoring {

Rgb8 value_colour(float v, MapKind kind, double lo, double hi) {
    if (!std::isfinite(v)) return {0, 0, 0};
    double t = 0.5;
    if (hi > lo) {
        t = std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
    } else if (v != lo) {
        t = v < lo ? 0.0 : 1.0;
    }
    return sim::turbo(kind == MapKind::kDisparity ? t : 1.0 - t);
}

std::vector<std::uint8_t> colour_map_values(std::span<const float> values, MapKind kind, double lo,
                                            double hi) {
    std::vector<std::uint8_t> rgb(3 * values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
        const Rgb8 c = value_colour(values[i], kind, lo, hi);
        std::copy(c.begin(), c.end(), rgb.begin() + 3 * i);
    }
    return rgb;
}

std::array<double, 2> value_range(std::span<const float> gt) {
    return {sim::percentile(gt, 0.01), sim::percentile(gt, 0.99)};
}

std::vector<Rgb8> value_colour_stops(MapKind kind, int count) {
    DS_CHECK(count >= 2, "{} colour stops", count);
    std::vector<Rgb8> stops;
    for (int i = 0; i < count; ++i) {
        const double t = i / (count - 1.0);
        stops.push_back(sim::turbo(kind == MapKind::kDisparity ? t : 1.0 - t));
    }
    return stops;
}

std::vector<Rgb8> error_colour_stops(int count) {
    DS_CHECK(count >= 2, "{} colour stops", count);
    std::vector<Rgb8> stops;
    for (int i = 0; i < count; ++i) stops.push_back(sim::diverging(-1.0 + 2.0 * i / (count - 1.0)));
    return stops;
}

std::vector<std::uint8_t> input_image_rgb(std::span<const float> image, int channels) {
    DS_CHECK(channels == 1 || channels == 3, "input image with {} channels", channels);
    DS_CHECK(image.size() % channels == 0, "{} samples of {} channels", image.size(), channels);
    const std::size_t pixels = image.size() / channels;
    std::vector<std::uint8_t> rgb(3 * pixels);
    for (std::size_t p = 0; p < pixels; ++p) {
        for (int c = 0; c < 3; ++c) {
            const float v = image[p * channels + (channels == 1 ? 0 : c)];
            rgb[3 * p + c] = std::isfinite(v) ? sim::srgb_encode8(v) : 0;
        }
    }
    return rgb;
}

}  // namespace depthsim::estimators::scoring
