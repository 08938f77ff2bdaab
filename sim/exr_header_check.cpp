#include "sim/exr_header_check.h"

#include "sim/error.h"
#include "sim/memory_limit.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <optional>
#include <string_view>
#include <utility>

namespace depthsim::sim {

namespace {

[[noreturn]] void refuse(const std::filesystem::path& path, const std::string& reason) {
    throw IoError(path.string() + ": cannot read EXR: " + reason);
}

// The bytes OpenEXR 3.1's reader of each fixed-size attribute type consumes: it reads the
// value's fields, whatever size the file declares, so the walk must do the same to stay in
// step with it (OpenEXR's "File Layout" gives the sizes).
constexpr std::array<std::pair<std::string_view, std::size_t>, 24> kFixedSizes{{
    {"box2i", 16},
    {"box2f", 16},
    {"chromaticities", 32},
    {"compression", 1},
    {"deepImageState", 1},
    {"double", 8},
    {"envmap", 1},
    {"float", 4},
    {"int", 4},
    {"keycode", 28},
    {"lineOrder", 1},
    {"m33d", 72},
    {"m33f", 36},
    {"m44d", 128},
    {"m44f", 64},
    {"rational", 8},
    {"tiledesc", 9},
    {"timecode", 8},
    {"v2d", 16},
    {"v2f", 8},
    {"v2i", 8},
    {"v3d", 24},
    {"v3f", 12},
    {"v3i", 12},
}};

std::optional<std::size_t> fixed_size(std::string_view type) {
    for (const auto& [name, size] : kFixedSizes) {
        if (name == type) return size;
    }
    return std::nullopt;
}

// Scan lines per chunk for each compression (Imf::Compression order); 256 (the most) for
// a value OpenEXR does not know, which it refuses later anyway.
std::int64_t lines_per_chunk(int compression) {
    constexpr std::array<int, 10> kLines{1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
    return compression >= 0 && compression < 10 ? kLines[static_cast<std::size_t>(compression)]
                                                : 256;
}

std::int64_t ceil_div(std::int64_t a, std::int64_t b) { return (a + b - 1) / b; }

// What the walk keeps of one header (OpenEXR's defaults when an attribute is absent).
struct PartHeader {
    std::int32_t window[4] = {0, 0, 63, 63};  // dataWindow: min x, min y, max x, max y
    int compression = 3;                      // ZIP_COMPRESSION
    std::int64_t channels = 0;
    bool tiled = false;
    std::uint32_t tile_x = 0, tile_y = 0;
};

// Reads the bytes the way OpenEXR's Xdr does (little-endian); a read past the end stops the
// walk (returns false), leaving the truncated file for OpenEXR to refuse.
class Walk {
  public:
    Walk(const std::filesystem::path& path, const std::string& bytes)
        : m_path(path), m_bytes(bytes) {}

    const std::filesystem::path& path() const { return m_path; }
    std::size_t pos() const { return m_pos; }
    std::size_t remaining() const { return m_bytes.size() - m_pos; }

    bool skip(std::uint64_t n) {
        if (n > remaining()) return false;
        m_pos += static_cast<std::size_t>(n);
        return true;
    }
    bool at_nul() const { return m_pos < m_bytes.size() && m_bytes[m_pos] == '\0'; }

    // A name as Xdr::read(is, Name::MAX_LENGTH, ...) reads it: at most 255 characters and
    // the terminating \0 (OpenEXR refuses a longer one).
    std::optional<std::string_view> name() {
        const std::size_t limit = std::min<std::size_t>(remaining(), 256);
        const void* nul = std::memchr(m_bytes.data() + m_pos, '\0', limit);
        if (nul == nullptr) return std::nullopt;
        const std::size_t length = static_cast<const char*>(nul) - (m_bytes.data() + m_pos);
        const std::string_view text(m_bytes.data() + m_pos, length);
        m_pos += length + 1;
        return text;
    }

    template <class T>
    std::optional<T> read() {
        if (remaining() < sizeof(T)) return std::nullopt;
        T value;
        std::memcpy(&value, m_bytes.data() + m_pos, sizeof(T));
        m_pos += sizeof(T);
        return value;
    }

    // A length the file claims for what follows: refused when the rest of the file is shorter.
    void claim(std::string_view attribute, std::int64_t bytes) const {
        if (bytes < 0 || static_cast<std::uint64_t>(bytes) > remaining()) {
            refuse(m_path, fmt::format("attribute '{}' claims {} bytes, {} remain", attribute,
                                       bytes, remaining()));
        }
    }

  private:
    const std::filesystem::path& m_path;
    const std::string& m_bytes;
    std::size_t m_pos = 8;  // after the magic number and the version field
};

// chlist: entries of a name and 16 bytes (type, pLinear, 3 reserved, x and y sampling)
// up to an empty name, read whatever size the attribute declares.
bool walk_channel_list(Walk& walk, PartHeader& part) {
    part.channels = 0;
    for (;;) {
        const auto name = walk.name();
        if (!name) return false;
        if (name->empty()) return true;
        if (!walk.skip(16)) return false;
        ++part.channels;
    }
}

// stringvector: (int32 length, characters) entries while the declared size lasts.
bool walk_string_vector(Walk& walk, std::string_view attribute, std::int32_t size) {
    std::int64_t read = 0;
    while (read < size) {
        const auto length = walk.read<std::int32_t>();
        if (!length) return false;
        walk.claim(attribute, *length);
        if (!walk.skip(static_cast<std::uint64_t>(*length))) return false;
        read += 4 + std::int64_t{*length};
    }
    return true;
}

// preview: width and height (uint32), then 4 bytes per pixel, allocated at the size claimed.
bool walk_preview(Walk& walk, std::string_view attribute) {
    const auto width = walk.read<std::uint32_t>();
    const auto height = walk.read<std::uint32_t>();
    if (!width || !height) return false;
    const std::uint64_t pixels = std::uint64_t{*width} * *height;  // < 2^64: no wrap
    if (pixels > walk.remaining() / 4) {
        refuse(walk.path(), fmt::format("attribute '{}' claims {} x {} pixels of 4 bytes, {} "
                                        "remain",
                                        attribute, *width, *height, walk.remaining()));
    }
    return walk.skip(pixels * 4);
}

// One attribute's value; false ends the walk.
bool walk_value(Walk& walk, std::string_view name, std::string_view type, std::int32_t size,
                PartHeader& part) {
    if (type == "chlist") return walk_channel_list(walk, part);
    if (type == "stringvector") return walk_string_vector(walk, name, size);
    if (type == "preview") return walk_preview(walk, name);
    if (const auto fixed = fixed_size(type)) return walk.skip(*fixed);
    // string, floatvector, idmanifest and every type OpenEXR does not know (kept opaque)
    // are allocated at the declared size and read whole.
    walk.claim(name, size);
    return walk.skip(static_cast<std::uint64_t>(size));
}

// Keeps what the size checks need of a fixed-size attribute just walked.
void keep(const std::string& bytes, std::size_t value, std::string_view name, std::string_view type,
          PartHeader& part) {
    if (name == "dataWindow" && type == "box2i") {
        std::memcpy(part.window, bytes.data() + value, 16);
    } else if (name == "compression" && type == "compression") {
        part.compression = static_cast<unsigned char>(bytes[value]);
    } else if (name == "tiles" && type == "tiledesc") {
        part.tiled = true;
        std::memcpy(&part.tile_x, bytes.data() + value, 4);
        std::memcpy(&part.tile_y, bytes.data() + value + 4, 4);
    }
}

// One header, up to and including its terminating \0; false when the walk stopped early.
bool walk_header(Walk& walk, const std::string& bytes, PartHeader& part) {
    for (;;) {
        const auto name = walk.name();
        if (!name) return false;
        if (name->empty()) return true;
        const auto type = walk.name();
        const auto size = walk.read<std::int32_t>();
        if (!type || !size || *size < 0) return false;
        const std::size_t value = walk.pos();
        if (!walk_value(walk, *name, *type, *size, part)) return false;
        keep(bytes, value, *name, *type, part);
    }
}

// Checks one part's data window and tiles, and returns its chunks (line blocks or level-0
// tiles), whose offsets follow the headers.
std::int64_t check_part(const std::filesystem::path& path, const PartHeader& part) {
    const std::int64_t width = std::int64_t{part.window[2]} - part.window[0] + 1;
    const std::int64_t height = std::int64_t{part.window[3]} - part.window[1] + 1;
    check_exr_frame_size(path, width, height, part.channels);
    if (!part.tiled) return ceil_div(height, lines_per_chunk(part.compression));
    // OpenEXR sizes its tile buffers by the tile, not the window; 2^26 samples (256 MiB of
    // float32, a 4096 x 4096 tile of 4 channels) is far above any tile in use.
    const std::int64_t tile = std::int64_t{part.tile_x} * part.tile_y;
    if (part.tile_x == 0 || part.tile_y == 0 ||
        tile * std::max<std::int64_t>(part.channels, 1) > (std::int64_t{1} << 26)) {
        refuse(path, fmt::format("unsupported tile size {}x{} with {} channels", part.tile_x,
                                 part.tile_y, part.channels));
    }
    return ceil_div(width, part.tile_x) * ceil_div(height, part.tile_y);
}

}  // namespace

void check_exr_frame_size(const std::filesystem::path& path, std::int64_t width,
                          std::int64_t height, std::int64_t channels) {
    // 2^28 pixels (16384 x 16384) and 2^30 samples (4 GiB of float32) bound what a header
    // can make depthsim allocate, whatever the memory limit.
    if (width < 1 || height < 1 || width * height > (std::int64_t{1} << 28)) {
        refuse(path, fmt::format("unsupported data window size {}x{}", width, height));
    }
    if (width * height * channels > (std::int64_t{1} << 30)) {
        refuse(path, fmt::format("a {}x{} data window with {} channels is more than 2^30 samples",
                                 width, height, channels));
    }
    const auto bytes = static_cast<std::uint64_t>(width * height * channels) * 4;
    if (bytes > memory_limit()) {
        refuse(path, fmt::format("decoding needs an estimated {} ({}x{} pixels, {} channels of "
                                 "4 bytes), above the memory limit of {} (raise it with "
                                 "--memory-limit)",
                                 format_bytes(bytes), width, height, channels,
                                 format_bytes(memory_limit())));
    }
}

void check_exr_header(const std::filesystem::path& path, const std::string& bytes) {
    constexpr std::uint32_t kTiled = 0x200, kMultiPart = 0x1000;
    if (bytes.size() < 8 || std::memcmp(bytes.data(), "\x76\x2f\x31\x01", 4) != 0) return;
    std::uint32_t version = 0;
    std::memcpy(&version, bytes.data() + 4, 4);
    Walk walk(path, bytes);
    std::int64_t chunks = 0;
    do {
        PartHeader part;
        part.tiled = (version & kTiled) != 0 && (version & kMultiPart) == 0;
        if (!walk_header(walk, bytes, part)) return;
        chunks += check_part(path, part);
    } while ((version & kMultiPart) != 0 && !walk.at_nul() && walk.remaining() > 0);
    if ((version & kMultiPart) != 0) walk.skip(1);  // the empty header ending the list
    // Each chunk has an 8-byte offset in the table that follows the headers; OpenEXR
    // allocates the table before reading it.
    if (static_cast<std::uint64_t>(chunks) > walk.remaining() / 8) {
        refuse(path, fmt::format("the header(s) need {} chunk offsets ({} bytes), but only {} "
                                 "bytes follow them",
                                 chunks, chunks * 8, walk.remaining()));
    }
}

}  // namespace depthsim::sim
