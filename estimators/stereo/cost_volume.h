#pragma once
// Cost volumes and grey images for stereo matching on a rectified pair.
//
// Conventions (Middlebury's): the left image is the reference; the pixel (x, y) of the left
// image at disparity d matches the pixel (x - d, y) of the right image, d = 0 .. D-1. A
// volume stores the D costs of one pixel contiguously (index (y * width + x) * D + d), so
// loops over the disparity are unit-stride and vectorise. Lower cost = better match.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace depthsim::estimators::stereo {

/// A single-channel image in grey levels (0 .. 255 for an 8-bit image; 16-bit and float
/// inputs are scaled to the same range), row-major, top row first.
struct GreyImage {
    int width = 0;
    int height = 0;
    std::vector<float> pixels;

    float at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

/// D matching costs per pixel of a width x height reference image.
template <typename T>
struct Volume {
    int width = 0;
    int height = 0;
    int disparities = 0;
    std::vector<T> data;

    Volume() = default;
    Volume(int w, int h, int d, T fill = T{})
        : width(w), height(h), disparities(d), data(static_cast<std::size_t>(w) * h * d, fill) {}

    /// The D costs of pixel (x, y).
    T* at(int x, int y) {
        return data.data() + (static_cast<std::size_t>(y) * width + x) * disparities;
    }
    const T* at(int x, int y) const {
        return data.data() + (static_cast<std::size_t>(y) * width + x) * disparities;
    }
};

/// Float costs: AD, BT, SAD, NCC and aggregated costs.
using CostVolume = Volume<float>;
/// Integer costs (census Hamming distances, quantised costs, SGM sums): the fast path.
using CostVolume16 = Volume<std::uint16_t>;

/// The integer volume as floats (e.g. census costs for box aggregation).
CostVolume to_float(const CostVolume16& volume);

/// The float volume rounded to integers and clamped to [0, max_cost] (the SGM input for the
/// AD and BT costs); `scale` multiplies first.
CostVolume16 quantise(const CostVolume& volume, float scale, std::uint16_t max_cost);

}  // namespace depthsim::estimators::stereo
