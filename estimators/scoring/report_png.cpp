#include "estimators/scoring/report_png.h"

#include "sim/png_io.h"

#include <vector>

namespace depthsim::estimators::scoring {

std::string base64_encode(std::string_view bytes) {
    static constexpr char kAlphabet[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    std::size_t i = 0;
    // Each 3 input bytes (24 bits) become 4 output characters of 6 bits each, high bits first.
    for (; i + 3 <= bytes.size(); i += 3) {
        const std::uint32_t v = (std::uint32_t{static_cast<std::uint8_t>(bytes[i])} << 16) |
                                (std::uint32_t{static_cast<std::uint8_t>(bytes[i + 1])} << 8) |
                                std::uint32_t{static_cast<std::uint8_t>(bytes[i + 2])};
        for (int shift = 18; shift >= 0; shift -= 6) out += kAlphabet[(v >> shift) & 63u];
    }
    const std::size_t rest = bytes.size() - i;
    if (rest > 0) {
        std::uint32_t v = std::uint32_t{static_cast<std::uint8_t>(bytes[i])} << 16;
        if (rest == 2) v |= std::uint32_t{static_cast<std::uint8_t>(bytes[i + 1])} << 8;
        out += kAlphabet[(v >> 18) & 63u];
        out += kAlphabet[(v >> 12) & 63u];
        out += rest == 2 ? kAlphabet[(v >> 6) & 63u] : '=';
        out += '=';
    }
    return out;
}

std::string png_data_uri(int width, int height, int channels,
                         std::span<const std::uint8_t> pixels) {
    const std::vector<std::uint8_t> png = sim::encode_png(width, height, channels, pixels);
    return "data:image/png;base64," +
           base64_encode(std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace depthsim::estimators::scoring
