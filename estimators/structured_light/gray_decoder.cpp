#include "estimators/structured_light/gray_decoder.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>

namespace depthsim::estimators::structured_light {

namespace {

GrayAxisLayout axis_layout(const sensors::PatternStack& stack, const char* axis, int count) {
    GrayAxisLayout layout;
    layout.index_count = count;
    for (int b = 0;; ++b) {
        const std::string name = fmt::format("gray.{}.{}", axis, b);
        const std::optional<int> bit = stack.index_of(name);
        if (!bit) break;
        layout.bits.push_back(*bit);
        if (const std::optional<int> inv = stack.index_of(name + ".inv")) {
            layout.inverses.push_back(*inv);
        }
    }
    if (!layout.inverses.empty() && layout.inverses.size() != layout.bits.size()) {
        throw sim::Error(
            fmt::format("pattern stack: gray.{} has inverses for only some bits", axis));
    }
    return layout;
}

// The code and ambiguity of one axis along one row, built bit by bit, MSB first.
struct RowCode {
    std::vector<std::uint32_t> code;
    std::vector<std::uint8_t> ambiguous;
    explicit RowCode(int width) : code(width, 0), ambiguous(width, 0) {}
};

// Decodes the rows of one captured stack; rows are independent.
struct RowDecoder {
    std::span<const std::span<const float>> planes;
    int width;
    const GrayLayout& layout;
    const PixelNoise& noise;
    const GrayDecodeOptions& options;

    bool has_reference() const { return layout.white >= 0 && layout.black >= 0; }
    const float* row_of(int plane, std::size_t row) const { return planes[plane].data() + row; }

    void decode_row(int y, GrayDecoding& out) const {
        const std::size_t row = static_cast<std::size_t>(y) * width;
        DecodeReason* reason = out.reason.data() + row;
        if (has_reference()) mark_low_contrast(row, reason);
        for (const auto& [axis, decoded] :
             {std::pair{&layout.columns, &out.columns}, std::pair{&layout.rows, &out.rows}}) {
            if (axis->bits.empty()) continue;
            const RowCode code = read_code(*axis, row);
            // Columns decide the pixel's reason; a refused row only loses the row.
            assign(code, *axis, axis == &layout.columns, row, reason, decoded->index);
        }
        // An axis decoded before a later one refused the pixel keeps no index.
        for (int x = 0; x < width; ++x) {
            if (reason[x] == DecodeReason::kValid) continue;
            if (!out.columns.index.empty()) out.columns.index[row + x] = -1;
            if (!out.rows.index.empty()) out.rows.index[row + x] = -1;
        }
    }

    // Shadow / contrast test from white and black.
    void mark_low_contrast(std::size_t row, DecodeReason* reason) const {
        const float* w = row_of(layout.white, row);
        const float* b = row_of(layout.black, row);
        for (int x = 0; x < width; ++x) {
            const double contrast = w[x] - b[x];
            const double sigma = std::sqrt(noise.variance_dn2(w[x]) + noise.variance_dn2(b[x]));
            const double threshold =
                std::max(options.min_contrast_dn, options.contrast_sigmas * sigma);
            if (!(contrast >= threshold)) reason[x] = DecodeReason::kLowContrast;
        }
    }

    RowCode read_code(const GrayAxisLayout& axis, std::size_t row) const {
        RowCode code(width);
        for (std::size_t k = 0; k < axis.bits.size(); ++k) {
            const float* p = row_of(axis.bits[k], row);
            if (!axis.inverses.empty() && options.bit_sigmas == 0.0) {
                add_bit_against_inverse(p, row_of(axis.inverses[k], row), code);
            } else {
                add_bit(p, axis.inverses.empty() ? nullptr : row_of(axis.inverses[k], row), row,
                        code);
            }
        }
        return code;
    }

    // The common case, kept branch-free so it vectorises: against the inverse, with a
    // fixed DN threshold for ambiguity.
    void add_bit_against_inverse(const float* p, const float* q, RowCode& code) const {
        const auto min_d = static_cast<float>(options.min_bit_difference_dn);
        for (int x = 0; x < width; ++x) {
            const float d = p[x] - q[x];
            code.code[x] = (code.code[x] << 1) | static_cast<std::uint32_t>(d > 0.0f);
            code.ambiguous[x] |= static_cast<std::uint8_t>(!(std::abs(d) >= min_d));
        }
    }

    // Against the inverse `q` or, without one, the mean of white and black, with the
    // ambiguity threshold from the noise of the difference.
    void add_bit(const float* p, const float* q, std::size_t row, RowCode& code) const {
        const float* w = has_reference() ? row_of(layout.white, row) : nullptr;
        const float* b = has_reference() ? row_of(layout.black, row) : nullptr;
        for (int x = 0; x < width; ++x) {
            double d;
            double variance;
            if (q != nullptr) {
                d = p[x] - q[x];
                variance = noise.variance_dn2(p[x]) + noise.variance_dn2(q[x]);
            } else {
                d = p[x] - 0.5 * (w[x] + b[x]);
                variance = noise.variance_dn2(p[x]) +
                           0.25 * (noise.variance_dn2(w[x]) + noise.variance_dn2(b[x]));
            }
            code.code[x] = (code.code[x] << 1) | (d > 0.0 ? 1u : 0u);
            const double threshold =
                std::max(options.min_bit_difference_dn, options.bit_sigmas * std::sqrt(variance));
            if (!(std::abs(d) >= threshold)) code.ambiguous[x] = 1;
        }
    }

    // The decoded index of every pixel the codes leave valid; else the reason, which
    // only the `primary` axis writes.
    void assign(const RowCode& code, const GrayAxisLayout& axis, bool primary, std::size_t row,
                DecodeReason* reason, std::vector<std::int32_t>& index) const {
        for (int x = 0; x < width; ++x) {
            const std::uint32_t decoded = sensors::gray_decode(code.code[x]);
            DecodeReason r = reason[x];
            if (r == DecodeReason::kValid && code.ambiguous[x]) r = DecodeReason::kAmbiguousBit;
            if (r == DecodeReason::kValid &&
                decoded >= static_cast<std::uint32_t>(axis.index_count)) {
                r = DecodeReason::kOutOfRange;
            }
            if (r == DecodeReason::kValid) {
                index[row + x] = static_cast<std::int32_t>(decoded);
            } else if (primary) {
                reason[x] = r;
            }
        }
    }
};

}  // namespace

GrayLayout gray_layout(const sensors::PatternStack& stack) {
    GrayLayout layout;
    layout.white = stack.index_of("white").value_or(-1);
    layout.black = stack.index_of("black").value_or(-1);
    layout.columns = axis_layout(stack, "col", stack.width());
    layout.rows = axis_layout(stack, "row", stack.height());
    const bool has_reference = layout.white >= 0 && layout.black >= 0;
    for (const GrayAxisLayout* a : {&layout.columns, &layout.rows}) {
        if (!a->bits.empty() && a->inverses.empty() && !has_reference) {
            throw sim::Error(
                "pattern stack: Gray code without inverse images needs \"white\" and \"black\" "
                "images to threshold against (set inverted or white_black)");
        }
    }
    return layout;
}

GrayDecoding decode_gray(std::span<const std::span<const float>> planes, int width, int height,
                         const GrayLayout& layout, const PixelNoise& noise,
                         const GrayDecodeOptions& options) {
    const std::size_t n = static_cast<std::size_t>(width) * height;
    for (const std::span<const float>& p : planes) DS_CHECK(p.size() == n, "{} != {}", p.size(), n);
    GrayDecoding out;
    out.reason.assign(n, DecodeReason::kValid);
    if (!layout.columns.bits.empty()) out.columns.index.assign(n, -1);
    if (!layout.rows.bits.empty()) out.rows.index.assign(n, -1);
    const RowDecoder decoder{planes, width, layout, noise, options};
    sim::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) decoder.decode_row(y, out);
    });
    return out;
}

}  // namespace depthsim::estimators::structured_light
