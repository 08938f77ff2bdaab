// NumPy .npy reader (see npy_reader.h). The format is NumPy's NEP 1 / "numpy.lib.format":
// 6 magic bytes "\x93NUMPY", major and minor version bytes, the header length (uint16 LE for
// version 1, uint32 LE for 2 and 3), then an ASCII (v3: UTF-8) Python dict literal padded with
// spaces and ended by '\n', then the data.

#include "estimators/scoring/npy_reader.h"

#include "sim/atomic_file.h"
#include "sim/error.h"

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

// The text of the value of 'key' in the header dict, up to the next top-level comma or '}'.
std::string_view dict_value(const fs::path& path, std::string_view header, std::string_view key) {
    std::size_t at = header.find("'" + std::string(key) + "'");
    if (at == std::string_view::npos) at = header.find("\"" + std::string(key) + "\"");
    if (at == std::string_view::npos) malformed(path, fmt::format("header has no '{}'", key));
    at = header.find(':', at);
    if (at == std::string_view::npos) malformed(path, fmt::format("no value for '{}'", key));
    ++at;
    while (at < header.size() && header[at] == ' ') ++at;
    std::size_t end = at;
    if (at < header.size() && header[at] == '(') {  // a tuple: through its ')'
        end = header.find(')', at);
        if (end == std::string_view::npos) malformed(path, fmt::format("unclosed '{}'", key));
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

struct Descr {
    int bytes = 0;
    bool is_float = false;
};

Descr parse_descr(const fs::path& path, std::string_view text) {
    const std::string_view kExpected = "'<f4', '<f8', '<u2' or '|u1' (little-endian)";
    if (text == "'<f4'") return {4, true};
    if (text == "'<f8'") return {8, true};
    if (text == "'<u2'") return {2, false};
    if (text == "'|u1'" || text == "'<u1'" || text == "'u1'") return {1, false};
    unsupported(path, "descr", std::string(kExpected), text);
}

float sample(const char* p, const Descr& d) {
    static_assert(std::endian::native == std::endian::little, "a big-endian host needs swaps");
    if (d.bytes == 4) {
        float v;
        std::memcpy(&v, p, 4);
        return v;
    }
    if (d.bytes == 8) {
        double v;
        std::memcpy(&v, p, 8);
        return static_cast<float>(v);
    }
    if (d.bytes == 2) {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return static_cast<float>(v);
    }
    return static_cast<float>(static_cast<unsigned char>(*p));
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
    if (fortran != "False") unsupported(path, "fortran_order", "False (C order)", fortran);
    const std::string_view shape_text = dict_value(path, header, "shape");
    const std::vector<long long> dims = parse_shape(path, shape_text);
    const bool two_d = dims.size() == 2 || (dims.size() == 3 && dims[2] == 1);
    if (!two_d || dims[0] < 1 || dims[1] < 1 || dims[0] > (1 << 28) || dims[1] > (1 << 28)) {
        unsupported(path, "shape", "(H, W) or (H, W, 1) with H, W >= 1", shape_text);
    }
    NpyArray out;
    out.height = static_cast<int>(dims[0]);
    out.width = static_cast<int>(dims[1]);
    out.integer = !descr.is_float;
    const std::size_t count = static_cast<std::size_t>(out.width) * out.height;
    const std::size_t need = count * descr.bytes;
    if (bytes.size() - data_at != need) {
        malformed(path,
                  fmt::format("a {} array of {}-byte samples needs {} bytes of data, found {}",
                              shape_text, descr.bytes, need, bytes.size() - data_at));
    }
    out.values.resize(count);
    const char* p = bytes.data() + data_at;
    for (std::size_t i = 0; i < count; ++i) out.values[i] = sample(p + i * descr.bytes, descr);
    return out;
}

}  // namespace depthsim::estimators::scoring
