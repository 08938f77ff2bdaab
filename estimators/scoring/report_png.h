#pragma once
// PNG pictures embedded in the HTML report as data: URIs (RFC 2397), so the page is one
// self-contained file that opens offline.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace depthsim::estimators::scoring {

/// Standard base64 (RFC 4648 section 4: alphabet A-Z a-z 0-9 + /, '=' padding, no line
/// breaks) of `bytes`.
std::string base64_encode(std::string_view bytes);

/// "data:image/png;base64,..." of an 8-bit PNG of interleaved pixels (1 grey, 3 RGB or 4 RGBA
/// channels, top row first; see sim::encode_png). Throws sim::IoError if encoding fails.
std::string png_data_uri(int width, int height, int channels, std::span<const std::uint8_t> pixels);

}  // namespace depthsim::estimators::scoring
