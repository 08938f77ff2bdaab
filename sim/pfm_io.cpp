#include "sim/pfm_io.h"

#include "sim/atomic_file.h"
#include "sim/error.h"

#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>

namespace depthsim::sim {

namespace fs = std::filesystem;

namespace {

static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559);

// Width and height are each bounded so that width * height * 3 * 4 cannot overflow.
constexpr std::int64_t kMaxSide = std::int64_t{1} << 28;

std::uint32_t byteswap32(std::uint32_t v) {
    return (v >> 24) | ((v >> 8) & 0x0000ff00u) | ((v << 8) & 0x00ff0000u) | (v << 24);
}

bool host_is_little_endian() { return std::endian::native == std::endian::little; }

}  // namespace

void write_pfm(const fs::path& path, int width, int height, int channels,
               std::span<const float> pixels) {
    DS_CHECK(width > 0 && height > 0 && (channels == 1 || channels == 3), "bad PFM shape {}x{}x{}",
             width, height, channels);
    const std::size_t row = static_cast<std::size_t>(width) * channels;
    DS_CHECK(pixels.size() == row * height, "{} samples for a {}x{}x{} image", pixels.size(), width,
             height, channels);
    std::string bytes = (channels == 1 ? "Pf\n" : "PF\n") + std::to_string(width) + " " +
                        std::to_string(height) + "\n-1\n";
    const std::size_t header = bytes.size();
    bytes.resize(header + pixels.size() * 4);
    char* out = bytes.data() + header;
    for (int y = height - 1; y >= 0; --y) {  // PFM stores the bottom row first
        for (std::size_t i = 0; i < row; ++i) {
            std::uint32_t bits = std::bit_cast<std::uint32_t>(pixels[y * row + i]);
            if (!host_is_little_endian()) bits = byteswap32(bits);
            std::memcpy(out, &bits, 4);
            out += 4;
        }
    }
    write_file_atomic(path, bytes);
}

namespace {

// Reads the PFM header: tokens separated by whitespace, the last followed by exactly one
// whitespace character before the pixel data (as in the Netpbm family).
class HeaderParser {
  public:
    HeaderParser(const fs::path& path, std::string_view bytes) : m_path(path), m_bytes(bytes) {}

    [[noreturn]] void fail(const std::string& reason) const {
        throw IoError(m_path.string() + ": cannot read PFM: " + reason);
    }

    std::string_view token(const char* what) {
        while (m_pos < m_bytes.size() && std::isspace(static_cast<unsigned char>(m_bytes[m_pos]))) {
            ++m_pos;
        }
        const std::size_t begin = m_pos;
        while (m_pos < m_bytes.size() &&
               !std::isspace(static_cast<unsigned char>(m_bytes[m_pos]))) {
            ++m_pos;
        }
        if (begin == m_pos) fail(std::string("header ends before the ") + what);
        if (m_pos == m_bytes.size()) fail(std::string("header ends after the ") + what);
        return m_bytes.substr(begin, m_pos - begin);
    }

    int side(const char* what) {
        const std::string_view text = token(what);
        std::int64_t value = 0;
        const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (error != std::errc() || end != text.data() + text.size() || value < 1 ||
            value > kMaxSide) {
            fail(std::string(what) + " must be an integer in [1, " + std::to_string(kMaxSide) +
                 "], found '" + printable(text) + "'");
        }
        return static_cast<int>(value);
    }

    double scale() {
        const std::string_view text = token("scale");
        double value = 0.0;
        const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value) ||
            value == 0.0) {
            fail("scale must be a non-zero number (negative: little-endian), found '" +
                 printable(text) + "'");
        }
        ++m_pos;  // the single whitespace character that ends the header
        return value;
    }

    std::size_t position() const { return m_pos; }

    // A header token quoted in a message: at most 16 characters, non-printables as '?'.
    static std::string printable(std::string_view text) {
        std::string out(text.substr(0, 16));
        for (char& c : out) {
            if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
        }
        return text.size() > 16 ? out + "..." : out;
    }

  private:
    const fs::path& m_path;
    std::string_view m_bytes;
    std::size_t m_pos = 0;
};

}  // namespace

ImageF read_pfm(const fs::path& path) {
    const std::string bytes = read_file_bytes(path, "PFM");
    HeaderParser parser(path, bytes);
    const std::string_view magic = parser.token("magic number");
    if (magic != "Pf" && magic != "PF") {
        parser.fail("header must start with 'Pf' or 'PF', found '" +
                    HeaderParser::printable(magic) + "'");
    }
    ImageF image;
    image.channels = magic == "PF" ? 3 : 1;
    image.width = parser.side("width");
    image.height = parser.side("height");
    const bool little_endian = parser.scale() < 0.0;
    image.bits = 32;
    image.is_float = true;
    const std::size_t row = static_cast<std::size_t>(image.width) * image.channels;
    const std::size_t expected = row * image.height * 4;
    const std::size_t found = bytes.size() - parser.position();
    if (found != expected) {
        parser.fail("a " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                    (image.channels == 1 ? " Pf" : " PF") + " needs " + std::to_string(expected) +
                    " bytes of pixel data, found " + std::to_string(found));
    }
    image.pixels.resize(row * image.height);
    const char* in = bytes.data() + parser.position();
    const bool swap = little_endian != host_is_little_endian();
    for (int y = image.height - 1; y >= 0; --y) {  // the bottom row comes first in the file
        for (std::size_t i = 0; i < row; ++i) {
            std::uint32_t bits = 0;
            std::memcpy(&bits, in, 4);
            in += 4;
            image.pixels[y * row + i] = std::bit_cast<float>(swap ? byteswap32(bits) : bits);
        }
    }
    return image;
}

}  // namespace depthsim::sim
