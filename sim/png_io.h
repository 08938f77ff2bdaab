#pragma once
// PNG output (8 and 16 bits per sample) and reading any image OpenImageIO can
// read. Pixels are interleaved, top row first: sample c of pixel (x, y) is at
// index (y * width + x) * channels + c. PNGs are written with no timestamp or
// other varying chunk, so the same pixels always give the same bytes.

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace depthsim::sim {

/// An image read from a file, samples as stored (see read_image); layout as above.
struct ImageF {
    int width = 0;
    int height = 0;
    int channels = 0;
    std::vector<float> pixels;
    int bits = 0;  // bits per sample of the stored type: 8, 16 or 32 (integers), 16/32/64 (floats)
    bool is_float = false;  // the stored samples are floating point (half, float, double)
};

/// Writes an 8-bit PNG with 1 (grey), 2 (grey + alpha), 3 (RGB) or 4 (RGBA, alpha not
/// premultiplied) channels atomically; throws IoError "PATH: cannot write[ PNG]: REASON".
void write_png(const std::filesystem::path& path, int width, int height, int channels,
               std::span<const std::uint8_t> pixels);
/// Writes a 16-bit PNG (e.g. KITTI disparity x 256), otherwise as the 8-bit overload.
void write_png(const std::filesystem::path& path, int width, int height, int channels,
               std::span<const std::uint16_t> pixels);

/// Encodes an 8-bit PNG with 1 to 4 channels (as write_png) into memory, e.g. for a data:
/// URI; the same pixels always give the same bytes. Throws IoError "cannot encode PNG: REASON".
std::vector<std::uint8_t> encode_png(int width, int height, int channels,
                                     std::span<const std::uint8_t> pixels);

/// Reads the first subimage of any file OpenImageIO can read, with samples as stored and
/// NOT normalised: 8-bit files give 0..255, 16-bit files 0..65535 (as KITTI and Middlebury
/// disparity PNGs need), float files their values; alpha is not premultiplied. Throws
/// IoError "PATH: cannot read image: REASON".
ImageF read_image(const std::filesystem::path& path);

}  // namespace depthsim::sim
