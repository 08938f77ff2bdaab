#include "tools/pipeline/frame_range.h"

#include "sim/error.h"

#include <fmt/format.h>

#include <charconv>
#include <optional>
#include <string_view>

namespace depthsim::pipeline {

namespace {

std::optional<std::int64_t> parse_int(std::string_view text) {
    std::int64_t value = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
    return value;
}

}  // namespace

FrameRange parse_frame_range(const std::string& text, std::int64_t count) {
    const std::string expectation = fmt::format(
        "--frames {}: expected A:B (frames A to B-1), A:, :B or N, with 0 <= A < B <= {} "
        "(the scene's frames.count)",
        text, count);
    FrameRange range{0, count};
    if (text.empty()) return range;
    const std::size_t colon = text.find(':');
    if (colon == std::string::npos) {
        const auto n = parse_int(text);
        if (!n) throw sim::UsageError(expectation);
        range = {*n, *n + 1};
    } else {
        const std::string a = text.substr(0, colon);
        const std::string b = text.substr(colon + 1);
        const auto begin = a.empty() ? std::optional<std::int64_t>(0) : parse_int(a);
        const auto end = b.empty() ? std::optional<std::int64_t>(count) : parse_int(b);
        if (!begin || !end) throw sim::UsageError(expectation);
        range = {*begin, *end};
    }
    if (range.begin < 0 || range.begin >= range.end || range.end > count) {
        throw sim::UsageError(expectation);
    }
    return range;
}

}  // namespace depthsim::pipeline
