// NumPy .npy reader (see npy_reader.h). The format is NumPy's NEP 1 / "numpy.lib.format":
// 6 magic bytes "\x93NUMPY", major and minor version bytes, the header length (uint16 LE for
// version 1, uint32 LE for 2 and 3), then an ASCII (v3: UTF-8) Python dict literal padded with
// spaces and ended by '\n', then the data.

#include "estimators/scoring/npy_reader.h"

#include "sim/atomic_file.h"
#include "sim/error.h"

#include <Eigen/Core>
#include <fmt/format.h>

#include <bit>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace depthsim::estimators::scoring {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void malformed(const fs::path& path, const std::string& reason) {
    throw sim::IoError(path.string() + ": cannot read NPY: " + reason);
}

[[noreturn]] void unsupported(const fs::path& path, const std::string& field,
                              const std::string& expectation, std::string_view found) {
    throw sim::ConfigError(path.string(), "",
                           fmt::format("'{}': expected {}, got {}", field, expectation, found));
}

// The text of the value of 'key' in the header dict, up to the next top-level comma or '}'
// (a tuple through its ')', a list - a structured dtype - through its last ']').
std::string_view dict_value(const fs::path& path, std::string_view header, std::string_view key) {
    std::size_t at = header.find("'" + std::string(key) + "'");
    if (at == std::string_view::npos) at = header.find("\"" + std::string(key) + "\"");
    if (at == std::string_view::npos) malformed(path, fmt::format("header has no '{}'", key));
    at = header.find(':', at);
    if (at == std::string_view::npos) malformed(path, fmt::format("no value for '{}'", key));
    ++at;
    while (at < header.size() && header[at] == ' ') ++at;
    std::size_t end = at;
    if (at < header.size() && (header[at] == '(' || header[at] == '[')) {
        end = header.find(header[at] == '(' ? ')' : ']', at);
        if (header[at] == '[') end = header.rfind(']');
        if (end == std::string_view::npos || end < at) {
            malformed(path, fmt::format("unclosed '{}'", key));
        }
        ++end;
    } else {
        while (end < header.size() && header[end] != ',' && header[end] != '}') ++end;
    }
    std::string_view value = header.substr(at, end - at);
    while (!value.empty() && value.back() == ' ') value.remove_suffix(1);
    return value;
}

std::vector<long long> parse_shape(const fs::path& path, std::string_view text) {
    if (text.size() < 2 || text.front() != '(' || text.back() != ')') {
        unsupported(path, "shape", "a tuple such as (480, 640)", text);
    }
    std::vector<long long> dims;
    std::string_view rest = text.substr(1, text.size() - 2);
    while (!rest.empty()) {
        while (!rest.empty() && (rest.front() == ' ' || rest.front() == ',')) rest.remove_prefix(1);
        if (rest.empty()) break;
        long long v = 0;
        const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), v);
        if (ec != std::errc() || v < 0) unsupported(path, "shape", "non-negative integers", text);
        dims.push_back(v);
        rest.remove_prefix(static_cast<std::size_t>(end - rest.data()));
    }
    return dims;
}

// A numeric dtype: kind 'f' (float), 'u' (unsigned), 'i' (signed) or 'b' (bool), its size in
// bytes and whether its bytes are stored big-endian.
struct Descr {
    char kind = 'f';
    int bytes = 4;
    bool big_endian = false;
};

constexpr std::string_view kDescrExpected =
    "a numeric dtype: '<f2', '<f4', '<f8', '|u1', '<u2', '<u4', '<u8', '|i1', '<i2', '<i4', "
    "'<i8' or '|b1', little- ('<') or big-endian ('>')";

// Why a dtype NumPy can write is refused, by its kind character.
std::string refusal(std::string_view text, char kind) {
    switch (kind) {
        case 'O':
            return fmt::format(
                "{} (Python objects; save a numeric array, e.g. "
                "a.astype(np.float32))",
                text);
        case 'c':
            return fmt::format("{} (complex numbers)", text);
        case 'U':
        case 'S':
        case 'a':
            return fmt::format("{} (strings)", text);
        case 'M':
        case 'm':
            return fmt::format("{} (dates or times)", text);
        case 'V':
            return fmt::format("{} (raw bytes)", text);
        default:
            return std::string(text);
    }
}

Descr parse_descr(const fs::path& path, std::string_view text) {
    if (!text.empty() && text.front() == '[') {
        unsupported(path, "descr", std::string(kDescrExpected),
                    fmt::format("{} (a structured dtype with named fields; save one field, "
                                "e.g. a['depth'])",
                                text));
    }
    if (text.size() < 4 || (text.front() != '\'' && text.front() != '"') ||
        text.back() != text.front()) {
        unsupported(path, "descr", std::string(kDescrExpected), text);
    }
    std::string_view d = text.substr(1, text.size() - 2);
    Descr out;
    const char order = d.empty() ? '\0' : d.front();
    if (order == '<' || order == '>' || order == '|' || order == '=') d.remove_prefix(1);
    out.big_endian = order == '>' || (order == '=' && std::endian::native == std::endian::big);
    if (d.empty()) unsupported(path, "descr", std::string(kDescrExpected), text);
    out.kind = d.front();
    int size = 0;
    const auto [end, ec] = std::from_chars(d.data() + 1, d.data() + d.size(), size);
    const bool numeric = ec == std::errc() && end == d.data() + d.size() &&
                         ((out.kind == 'f' && (size == 2 || size == 4 || size == 8)) ||
                          ((out.kind == 'u' || out.kind == 'i') &&
                           (size == 1 || size == 2 || size == 4 || size == 8)) ||
                          (out.kind == 'b' && size == 1));
    if (!numeric) unsupported(path, "descr", std::string(kDescrExpected), refusal(text, out.kind));
    out.bytes = size;
    return out;
}

// The sample at `p` as an unsigned integer of d.bytes bytes in host order.
std::uint64_t load_bits(const char* p, const Descr& d) {
    unsigned char b[8];
    std::memcpy(b, p, static_cast<std::size_t>(d.bytes));
    std::uint64_t v = 0;
    for (int i = 0; i < d.bytes; ++i) {
        const int byte = d.big_endian ? i : d.bytes - 1 - i;  // most significant first
        v = (v << 8) | b[byte];
    }
    return v;
}

float sample(const char* p, const Descr& d) {
    const std::uint64_t v = load_bits(p, d);
    if (d.kind == 'f') {
        if (d.bytes == 2) {
            const Eigen::half h =
                Eigen::half_impl::raw_uint16_to_half(static_cast<std::uint16_t>(v));
            return static_cast<float>(h);
        }
        if (d.bytes == 4) return std::bit_cast<float>(static_cast<std::uint32_t>(v));
        return static_cast<float>(std::bit_cast<double>(v));
    }
    if (d.kind == 'i') {  // sign-extend from d.bytes bytes
        const int shift = 64 - 8 * d.bytes;
        return static_cast<float>(static_cast<std::int64_t>(v << shift) >> shift);
    }
    return static_cast<float>(v);  // 'u' and 'b'
}

}  // namespace

NpyArray read_npy(const fs::path& path) {
    const std::string bytes = sim::read_file_bytes(path, "NPY");
    if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0) {
        malformed(path, "not a .npy file (no \\x93NUMPY magic)");
    }
    const int major = static_cast<unsigned char>(bytes[6]);
    if (major < 1 || major > 3) malformed(path, fmt::format("unknown format version {}", major));
    const std::size_t len_bytes = major == 1 ? 2 : 4;
    if (bytes.size() < 8 + len_bytes) malformed(path, "file ends inside the header");
    std::size_t header_len = static_cast<unsigned char>(bytes[8]) |
                             static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8;
    if (len_bytes == 4) {
        header_len |= static_cast<std::size_t>(static_cast<unsigned char>(bytes[10])) << 16 |
                      static_cast<std::size_t>(static_cast<unsigned char>(bytes[11])) << 24;
    }
    const std::size_t data_at = 8 + len_bytes + header_len;
    if (data_at > bytes.size()) malformed(path, "file ends inside the header");
    const std::string_view header(bytes.data() + 8 + len_bytes, header_len);

    const Descr descr = parse_descr(path, dict_value(path, header, "descr"));
    const std::string_view fortran = dict_value(path, header, "fortran_order");
    if (fortran != "False" && fortran != "True") {
        unsupported(path, "fortran_order", "True or False", fortran);
    }
    const std::string_view shape_text = dict_value(path, header, "shape");
    const std::vector<long long> dims = parse_shape(path, shape_text);
    const bool two_d = dims.size() == 2 || (dims.size() == 3 && dims[2] == 1);
    if (!two_d || dims[0] < 1 || dims[1] < 1 || dims[0] > (1 << 28) || dims[1] > (1 << 28)) {
        unsupported(path, "shape", "(H, W) or (H, W, 1) with H, W >= 1", shape_text);
    }
    NpyArray out;
    out.height = static_cast<int>(dims[0]);
    out.width = static_cast<int>(dims[1]);
    out.integer = descr.kind != 'f';
    const std::size_t count = static_cast<std::size_t>(out.width) * out.height;
    const std::size_t need = count * descr.bytes;
    if (bytes.size() - data_at != need) {
        malformed(path,
                  fmt::format("a {} array of {}-byte samples needs {} bytes of data, found {}",
                              shape_text, descr.bytes, need, bytes.size() - data_at));
    }
    out.values.resize(count);
    const char* p = bytes.data() + data_at;
    const std::size_t w = static_cast<std::size_t>(out.width);
    const std::size_t h = static_cast<std::size_t>(out.height);
    // Fortran order stores the first index fastest: element (y, x) is sample x * H + y.
    const bool column_major = fortran == "True";
    for (std::size_t y = 0; y < h; ++y) {
        for (std::size_t x = 0; x < w; ++x) {
            const std::size_t at = column_major ? x * h + y : y * w + x;
            out.values[y * w + x] = sample(p + at * descr.bytes, descr);
        }
    }
    return out;
}

}  // namespace depthsim::estimators::scoring
