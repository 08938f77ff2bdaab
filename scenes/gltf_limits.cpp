#include "scenes/gltf_limits.h"

#include "scenes/asset_error.h"
#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/memory_limit.h"
#include "sim/params.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <vector>

namespace depthsim::scenes::gltf {

namespace {

std::uint32_t big_endian_32(const unsigned char* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
           std::uint32_t{p[3]};
}

std::uint32_t big_endian_16(const unsigned char* p) {
    return (std::uint32_t{p[0]} << 8) | std::uint32_t{p[1]};
}

std::uint32_t little_endian_32(const unsigned char* p) {
    return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) |
           (std::uint32_t{p[3]} << 24);
}

// PNG (ISO/IEC 15948): the signature, then the IHDR chunk with width and height first.
ImageHeader png_header(const unsigned char* bytes, std::size_t size) {
    ImageHeader header{"PNG"};
    if (size >= 24 && std::memcmp(bytes + 12, "IHDR", 4) == 0) {
        header.width = big_endian_32(bytes + 16);
        header.height = big_endian_32(bytes + 20);
        header.complete = true;
    }
    return header;
}

// JPEG (ITU T.81, B.1.1): marker segments after SOI until a start-of-frame, whose data is
// precision (1 byte), height and width (2 bytes each).
ImageHeader jpeg_header(const unsigned char* bytes, std::size_t size) {
    ImageHeader header{"JPEG"};
    std::size_t at = 2;
    while (at + 4 <= size) {
        if (bytes[at] != 0xFF) return header;
        const unsigned marker = bytes[at + 1];
        if (marker == 0xFF) {  // fill byte
            ++at;
            continue;
        }
        if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length
            at += 2;
            continue;
        }
        const std::size_t length = big_endian_16(bytes + at + 2);
        const bool start_of_frame =
            marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
        if (start_of_frame) {
            if (at + 9 > size) return header;
            header.height = big_endian_16(bytes + at + 5);
            header.width = big_endian_16(bytes + at + 7);
            header.complete = true;
            return header;
        }
        if (length < 2) return header;
        at += 2 + length;
    }
    return header;
}

}  // namespace

ImageHeader read_image_header(const unsigned char* bytes, std::size_t size) {
    static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
    if (size >= 8 && std::memcmp(bytes, kPng, 8) == 0) return png_header(bytes, size);
    if (size >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) {
        return jpeg_header(bytes, size);
    }
    return {};
}

bool image_loader(tinygltf::Image* image, int image_index, std::string* err, std::string* warn,
                  int req_width, int req_height, const unsigned char* bytes, int size,
                  void* context) {
    auto* load = static_cast<ImageLoadContext*>(context);
    const auto fail = [&](const std::string& reason) {
        if (err != nullptr) *err += fmt::format("image {}: {}\n", image_index, reason);
        return false;
    };
    const ImageHeader header =
        read_image_header(bytes, size > 0 ? static_cast<std::size_t>(size) : 0);
    if (header.format == nullptr) {
        return fail("not a PNG or JPEG file (glTF 2.0 images are image/png or image/jpeg)");
    }
    if (header.complete) {
        if (header.width > kMaxTextureSide || header.height > kMaxTextureSide) {
            return fail(fmt::format("{} of {} x {} px is larger than {} px a side", header.format,
                                    header.width, header.height, kMaxTextureSide));
        }
        // At most 4 channels of 16 bits while decoding, then 4 floats a texel once imported.
        const auto texels = static_cast<std::uint64_t>(header.width * header.height);
        load->decoded_bytes += texels * (8 + 16);
        if (load->decoded_bytes > sim::memory_limit()) {
            return fail(fmt::format(
                "decoding the images up to this one ({} x {} px) needs an estimated {}, above "
                "the memory limit of {} (raise it with --memory-limit)",
                header.width, header.height, sim::format_bytes(load->decoded_bytes),
                sim::format_bytes(sim::memory_limit())));
        }
    }
    return tinygltf::LoadImageData(image, image_index, err, warn, req_width, req_height, bytes,
                                   size, load);
}

void check_glb(const std::string& bytes) {
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
    if (bytes.size() < 20 || std::memcmp(p, "glTF", 4) != 0) {
        throw AssetError("not a .glb file (expected the magic \"glTF\" and a 12-byte header)");
    }
    const std::uint32_t version = little_endian_32(p + 4);
    const std::uint32_t length = little_endian_32(p + 8);
    if (version != 2) throw AssetError(fmt::format("GLB version {} (expected 2)", version));
    if (length > bytes.size()) {
        throw AssetError(fmt::format("GLB header gives a length of {} bytes, the file has {}",
                                     length, bytes.size()));
    }
    const std::uint32_t json_length = little_endian_32(p + 12);
    if (std::memcmp(p + 16, "JSON", 4) != 0 || json_length > bytes.size() - 20) {
        throw AssetError("the first GLB chunk is not a JSON chunk within the file");
    }
    const std::string_view json(bytes.data() + 20, json_length);
    if (const int line = sim::line_too_deep(json); line != 0) {
        throw AssetError(
            fmt::format("JSON nests deeper than {} levels at line {}", sim::kMaxJsonDepth, line));
    }
}

namespace {

bool regular_file_exists(const std::string& path, void*) {
    std::error_code ec;
    return std::filesystem::is_regular_file(path, ec);
}

std::string expand_file_path(const std::string& path, void*) { return path; }

// Reads a file a URI names; a failure is reported to tinygltf, which names the URI.
bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void*) {
    const auto fail = [&](const std::string& reason) {
        if (err != nullptr) *err += "cannot read '" + path + "': " + reason + "\n";
        return false;
    };
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return fail("not a regular file");
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    const std::uint64_t most = std::min<std::uint64_t>(sim::memory_limit(), 0x7fffffff);
    if (ec) return fail(ec.message());
    if (size > most) {
        return fail(fmt::format("the file has {}, more than depthsim reads ({})",
                                sim::format_bytes(size), sim::format_bytes(most)));
    }
    try {
        const std::string bytes = sim::read_file_bytes(path, "glTF resource");
        out->assign(bytes.begin(), bytes.end());
    } catch (const sim::Error& e) {
        return fail(e.what());
    }
    return true;
}

bool refuse_writing(std::string* err, const std::string& path, const std::vector<unsigned char>&,
                    void*) {
    if (err != nullptr) *err += "depthsim does not write glTF files ('" + path + "')\n";
    return false;
}

}  // namespace

tinygltf::FsCallbacks file_callbacks() {
    return {regular_file_exists, expand_file_path, read_whole_file, refuse_writing, nullptr};
}

}  // namespace depthsim::scenes::gltf
