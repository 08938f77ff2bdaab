#include "tools/pipeline/score_report_image.h"

#include "sim/error.h"
#include "sim/png_io.h"
#include "sim/preview.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace depthsim::pipeline {

namespace {

// IEC 61966-2-1 sRGB decoding of a value in [0, 1].
float srgb_to_linear(double e) {
    return static_cast<float>(e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4));
}

}  // namespace

void add_report_image(estimators::scoring::ReportInputs& in, const std::string& image_file,
                      const estimators::scoring::ScoreMap& gt) {
    if (!image_file.empty()) {
        const sim::ImageF img = sim::read_image(image_file);
        if (img.width != gt.width || img.height != gt.height) {
            throw sim::ConfigError(image_file, "",
                                   fmt::format("--image is {} x {}, expected the ground truth's "
                                               "{} x {}",
                                               img.width, img.height, gt.width, gt.height));
        }
        // Colour channels only (grey or RGB, alpha dropped); integers are normalised by their
        // range and taken as sRGB-encoded, floats as linear.
        const int colour = img.channels >= 3 ? 3 : 1;
        const double full = img.bits == 8 ? 255.0 : img.bits == 16 ? 65535.0 : 1.0;
        const bool encoded = img.bits == 8 || img.bits == 16;
        in.image.resize(static_cast<std::size_t>(img.width) * img.height * colour);
        for (std::size_t p = 0; p < static_cast<std::size_t>(img.width) * img.height; ++p) {
            for (int c = 0; c < colour; ++c) {
                const double v = img.pixels[p * img.channels + c] / full;
                in.image[p * colour + c] =
                    encoded ? srgb_to_linear(std::clamp(v, 0.0, 1.0)) : static_cast<float>(v);
            }
        }
        in.image_width = img.width;
        in.image_height = img.height;
        in.image_channels = colour;
        in.image_source = image_file;
        return;
    }
    if (!gt.frame || !gt.frame->find("R") || !gt.frame->find("G") || !gt.frame->find("B")) return;
    const auto r = gt.frame->floats("R"), g = gt.frame->floats("G"), b = gt.frame->floats("B");
    std::vector<float> luminance(r.size());
    for (std::size_t i = 0; i < r.size(); ++i) {
        luminance[i] = 0.2126f * r[i] + 0.7152f * g[i] + 0.0722f * b[i];
    }
    const double white = sim::percentile(luminance, 0.99);
    // As the frame previews (sim::image_preview): the 99th percentile of luminance at 0.8.
    const double scale = white > 0.0 && std::isfinite(white) ? 0.8 / white : 1.0;
    in.image.resize(r.size() * 3);
    for (std::size_t i = 0; i < r.size(); ++i) {
        in.image[3 * i] = static_cast<float>(r[i] * scale);
        in.image[3 * i + 1] = static_cast<float>(g[i] * scale);
        in.image[3 * i + 2] = static_cast<float>(b[i] * scale);
    }
    in.image_width = gt.width;
    in.image_height = gt.height;
    in.image_channels = 3;
    in.image_source = gt.source + " (R, G, B)";
}

}  // namespace depthsim::pipeline
