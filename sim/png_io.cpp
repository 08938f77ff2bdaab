#include "sim/png_io.h"

#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/memory_limit.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace depthsim::sim {

namespace fs = std::filesystem;

namespace {

// OpenImageIO's messages may end in a newline; an empty one gets a generic reason.
std::string clean_reason(std::string message) {
    while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) {
        message.pop_back();
    }
    return message.empty() ? std::string("unknown OpenImageIO error") : message;
}

// Encodes in memory; `name` is only used by OpenImageIO for its messages. Throws IoError
// "WHAT: REASON".
std::vector<unsigned char> encode_png_any(const std::string& name, const std::string& what,
                                          int width, int height, int channels, OIIO::TypeDesc type,
                                          const void* pixels) {
    const auto fail = [&](const std::string& reason) {
        return IoError(what + ": " + clean_reason(reason));
    };
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create("png");
    if (!out) throw fail(OIIO::geterror());
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    if (!out->set_ioproxy(&proxy)) throw fail(out->geterror());
    OIIO::ImageSpec spec(width, height, channels, type);
    // Store the samples as given: no division by alpha (OIIO assumes premultiplied input).
    spec.attribute("oiio:UnassociatedAlpha", 1);
    if (!out->open(name, spec) || !out->write_image(type, pixels) || !out->close()) {
        throw fail(out->geterror());
    }
    return bytes;
}

// The PNG is encoded in memory and then written with write_file_atomic, so file-system
// errors carry errno's reason and name the final path, not the temporary.
void write_png_any(const fs::path& path, int width, int height, int channels, OIIO::TypeDesc type,
                   const void* pixels) {
    const std::vector<unsigned char> bytes = encode_png_any(
        path.string(), path.string() + ": cannot write PNG", width, height, channels, type, pixels);
    write_file_atomic(path,
                      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void check_pixels(int width, int height, int channels, std::size_t size) {
    DS_CHECK(width > 0 && height > 0 && channels >= 1 && channels <= 4, "bad PNG shape {}x{}x{}",
             width, height, channels);
    DS_CHECK(size == static_cast<std::size_t>(width) * height * channels,
             "{} samples for a {}x{}x{} image", size, width, height, channels);
}

}  // namespace

void write_png(const fs::path& path, int width, int height, int channels,
               std::span<const std::uint8_t> pixels) {
    check_pixels(width, height, channels, pixels.size());
    write_png_any(path, width, height, channels, OIIO::TypeDesc::UINT8, pixels.data());
}

void write_png(const fs::path& path, int width, int height, int channels,
               std::span<const std::uint16_t> pixels) {
    check_pixels(width, height, channels, pixels.size());
    write_png_any(path, width, height, channels, OIIO::TypeDesc::UINT16, pixels.data());
}

std::vector<std::uint8_t> encode_png(int width, int height, int channels,
                                     std::span<const std::uint8_t> pixels) {
    check_pixels(width, height, channels, pixels.size());
    return encode_png_any("memory.png", "cannot encode PNG", width, height, channels,
                          OIIO::TypeDesc::UINT8, pixels.data());
}

namespace {

[[noreturn]] void throw_read_error(const fs::path& path, const std::string& reason) {
    throw IoError(path.string() + ": cannot read image: " + reason);
}

// OpenImageIO reports a missing file vaguely; ask the file system first for errno's reason.
void check_readable(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw_read_error(path, std::error_code(errno, std::generic_category()).message());
    struct stat info {};
    const bool is_directory = ::fstat(fd, &info) == 0 && S_ISDIR(info.st_mode);
    ::close(fd);
    if (is_directory)
        throw_read_error(path, std::error_code(EISDIR, std::generic_category()).message());
}

template <typename T>
void read_as(const fs::path& path, OIIO::ImageInput& in, OIIO::TypeDesc type, ImageF& image) {
    std::vector<T> stored(image.pixels.size());
    if (!in.read_image(0, 0, 0, image.channels, type, stored.data())) {
        throw_read_error(path, clean_reason(in.geterror()));
    }
    for (std::size_t i = 0; i < stored.size(); ++i) image.pixels[i] = static_cast<float>(stored[i]);
}

// Reads in the stored integer type so that OIIO does not normalise to [0, 1]; floats as float.
void read_samples(const fs::path& path, OIIO::ImageInput& in, ImageF& image) {
    const OIIO::ImageSpec& spec = in.spec();
    const OIIO::TypeDesc stored = spec.channelformats.empty() ? spec.format : OIIO::TypeDesc::FLOAT;
    image.bits = static_cast<int>(stored.size() * 8);
    image.is_float = stored.is_floating_point();
    switch (stored.basetype) {
        case OIIO::TypeDesc::UINT8:
            return read_as<std::uint8_t>(path, in, stored, image);
        case OIIO::TypeDesc::INT8:
            return read_as<std::int8_t>(path, in, stored, image);
        case OIIO::TypeDesc::UINT16:
            return read_as<std::uint16_t>(path, in, stored, image);
        case OIIO::TypeDesc::INT16:
            return read_as<std::int16_t>(path, in, stored, image);
        case OIIO::TypeDesc::UINT32:
            return read_as<std::uint32_t>(path, in, stored, image);
        case OIIO::TypeDesc::INT32:
            return read_as<std::int32_t>(path, in, stored, image);
        case OIIO::TypeDesc::HALF:
        case OIIO::TypeDesc::FLOAT:
        case OIIO::TypeDesc::DOUBLE:
            return read_as<float>(path, in, OIIO::TypeDesc::FLOAT, image);
        default:
            throw_read_error(path, std::string("unsupported sample type ") + stored.c_str());
    }
}

// A PNG row is a filter byte and at least 1 bit per pixel (1-bit grey or palette), and
// deflate expands at most 1032:1 (zlib's technical notes), so a header claiming more rows
// than the file could hold is refused before anything is allocated or decoded.
void check_png_size(const fs::path& path, OIIO::ImageInput& in) {
    if (std::string_view(in.format_name()) != "png") return;
    std::error_code ec;
    const std::uintmax_t file_size = fs::file_size(path, ec);
    if (ec) return;  // reading reports it
    const OIIO::ImageSpec& spec = in.spec();
    const std::uintmax_t least_bytes =
        static_cast<std::uintmax_t>(spec.height) * (1 + (spec.width + 7) / 8);
    if (least_bytes > 1032 * file_size + 65536) {
        throw_read_error(path, "the PNG header claims " + std::to_string(spec.width) + " x " +
                                   std::to_string(spec.height) + " pixels (at least " +
                                   std::to_string(least_bytes) +
                                   " bytes uncompressed), more than a " +
                                   std::to_string(file_size) + "-byte file can hold");
    }
}

// A chunk type as text, bytes outside printable ASCII as \xNN (a corrupt file's may be any).
std::string printable(const std::string& text) {
    std::string out;
    for (const char c : text) {
        const auto b = static_cast<unsigned char>(c);
        out += b >= 0x20 && b < 0x7f ? std::string(1, c) : fmt::format("\\x{:02x}", b);
    }
    return out;
}

// libpng allocates each chunk at the length it claims before reading it (a 310-byte file
// claiming a 1.7 GB text chunk made it allocate that much), so the chunk lengths of a PNG are
// checked against the file first: a chunk is a 4-byte big-endian length (at most 2^31 - 1,
// ISO/IEC 15948 5.3), a 4-byte type, the data and a 4-byte CRC. A file cut short after a
// whole chunk is left to libpng, which refuses it.
void check_png_chunks(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    char signature[8] = {};
    if (!in.read(signature, 8) || std::memcmp(signature, "\x89PNG\r\n\x1a\n", 8) != 0) return;
    in.seekg(0, std::ios::end);
    const std::uint64_t size = static_cast<std::uint64_t>(in.tellg());
    std::uint64_t pos = 8;
    while (size - pos >= 8) {
        unsigned char head[8];
        in.seekg(static_cast<std::streamoff>(pos));
        if (!in.read(reinterpret_cast<char*>(head), 8)) return;
        const std::uint64_t length = std::uint64_t{head[0]} << 24 | std::uint64_t{head[1]} << 16 |
                                     std::uint64_t{head[2]} << 8 | head[3];
        const std::string type(reinterpret_cast<const char*>(head + 4), 4);
        const std::uint64_t remaining = size - pos - 8;
        if (length > 0x7fffffff || length + 4 > remaining) {
            throw_read_error(
                path, fmt::format("PNG chunk '{}' at byte {} claims {} bytes, {} "
                                  "remain",
                                  printable(type), pos, length, remaining < 4 ? 0 : remaining - 4));
        }
        if (type == "IEND") return;
        pos += 12 + length;
    }
}

}  // namespace

ImageF read_image(const fs::path& path) {
    check_readable(path);
    check_png_chunks(path);
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // alpha as stored, not premultiplied
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path.string(), &config);
    if (!in) throw_read_error(path, clean_reason(OIIO::geterror()));
    const OIIO::ImageSpec& spec = in->spec();
    // 2^30 samples (16384 x 16384 x 4) bound the allocation a corrupt header can request.
    const std::int64_t pixels = std::int64_t{spec.width} * spec.height;
    if (spec.width < 1 || spec.height < 1 || spec.depth != 1 || spec.nchannels < 1 ||
        pixels * spec.nchannels > (std::int64_t{1} << 30)) {
        throw_read_error(path, "unsupported image size " + std::to_string(spec.width) + "x" +
                                   std::to_string(spec.height) + "x" + std::to_string(spec.depth) +
                                   " with " + std::to_string(spec.nchannels) + " channels");
    }
    check_png_size(path, *in);
    // The samples as stored and as float, both held while converting.
    const std::uint64_t bytes =
        static_cast<std::uint64_t>(pixels) * spec.nchannels * (4 + spec.format.size());
    if (bytes > memory_limit()) {
        throw_read_error(path, fmt::format("decoding needs an estimated {} ({}x{} pixels, {} "
                                           "channels), above the memory limit of {} (raise it "
                                           "with --memory-limit)",
                                           format_bytes(bytes), spec.width, spec.height,
                                           spec.nchannels, format_bytes(memory_limit())));
    }
    ImageF image;
    image.width = spec.width;
    image.height = spec.height;
    image.channels = spec.nchannels;
    image.pixels.resize(static_cast<std::size_t>(pixels) * spec.nchannels);
    read_samples(path, *in, image);
    return image;
}

}  // namespace depthsim::sim
