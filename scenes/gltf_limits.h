#pragma once
// Limits on what a glTF file may ask for, checked before anything is allocated: the JSON's
// nesting depth, the size of embedded images, the .glb container. Internal to scenes/.

#include <tiny_gltf.h>

#include <cstdint>
#include <string>

namespace depthsim::scenes::gltf {

/// Largest side of a texture image, px (that of the largest GPU textures; an 8-bit RGBA
/// image this size decodes to 1 GiB).
inline constexpr int kMaxTextureSide = 16384;

/// The width and height a PNG or JPEG file declares in its header, read without decoding.
struct ImageHeader {
    const char* format = nullptr;  // "PNG", "JPEG", or nullptr when neither
    std::int64_t width = 0, height = 0;
    bool complete = false;  // whether the header held a size
};

/// Reads the header of `bytes` (PNG IHDR, JPEG SOFn).
ImageHeader read_image_header(const unsigned char* bytes, std::size_t size);

/// What tinygltf passes to image_loader(). tinygltf 2.7's own loader reads its user data
/// as `struct LoadImageDataOption { bool preserve_channels; }`, declared only inside its
/// implementation; this struct starts with the same member.
struct ImageLoadContext {
    bool preserve_channels = true;    // grey and RGB images are expanded by the importer
    std::uint64_t decoded_bytes = 0;  // the images decoded so far, to bound their sum
};

/// tinygltf's image callback: refuses an image that is neither PNG nor JPEG, larger than
/// kMaxTextureSide, or that would take the decoded images above the memory limit
/// (sim/memory_limit.h), before decoding; then decodes it with tinygltf::LoadImageData.
bool image_loader(tinygltf::Image* image, int image_index, std::string* err, std::string* warn,
                  int req_width, int req_height, const unsigned char* bytes, int size,
                  void* context);

/// tinygltf's file-system callbacks for the buffers and images a glTF names by URI: only a
/// regular file counts as existing (tinygltf's own check accepts a folder, whose reading then
/// asks for 2^63 bytes), and a file is read only when its size is within the memory limit.
tinygltf::FsCallbacks file_callbacks();

/// Checks a .glb container (glTF 2.0, "GLB File Format Specification": the 12-byte header,
/// the JSON chunk) and the nesting depth of its JSON; throws AssetError.
void check_glb(const std::string& bytes);

}  // namespace depthsim::scenes::gltf
