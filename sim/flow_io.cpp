#include "sim/flow_io.h"

#include "sim/atomic_file.h"
#include "sim/error.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace depthsim::sim {

namespace fs = std::filesystem;

namespace {

static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559);
static_assert(std::endian::native == std::endian::little, ".flo I/O assumes a little-endian host");

constexpr float kTag = 202021.25f;  // "PIEH"
constexpr std::int64_t kMaxSide = std::int64_t{1} << 28;
constexpr std::size_t kHeader = 12;

void put(std::string& bytes, std::size_t at, const void* value) {
    std::memcpy(bytes.data() + at, value, 4);
}

template <typename T>
T get(const std::string& bytes, std::size_t at) {
    T value;
    std::memcpy(&value, bytes.data() + at, 4);
    return value;
}

}  // namespace

void write_flo(const fs::path& path, int width, int height, std::span<const float> u,
               std::span<const float> v) {
    const std::size_t n = static_cast<std::size_t>(width) * height;
    DS_CHECK(width > 0 && height > 0 && u.size() == n && v.size() == n,
             "{}x{} flow with {} and {} samples", width, height, u.size(), v.size());
    std::string bytes(kHeader + 8 * n, '\0');
    const std::int32_t w = width, h = height;
    put(bytes, 0, &kTag);
    put(bytes, 4, &w);
    put(bytes, 8, &h);
    for (std::size_t i = 0; i < n; ++i) {
        const float a = std::isnan(u[i]) || std::isnan(v[i]) ? kUnknownFlow : u[i];
        const float b = std::isnan(u[i]) || std::isnan(v[i]) ? kUnknownFlow : v[i];
        put(bytes, kHeader + 8 * i, &a);
        put(bytes, kHeader + 8 * i + 4, &b);
    }
    write_file_atomic(path, bytes);
}

FlowField read_flo(const fs::path& path) {
    const std::string bytes = read_file_bytes(path, ".flo");
    const auto fail = [&](const std::string& reason) {
        throw IoError(path.string() + ": cannot read .flo: " + reason);
    };
    if (bytes.size() < kHeader) {
        fail("the file has " + std::to_string(bytes.size()) +
             " bytes, fewer than the 12 of a header");
    }
    if (get<float>(bytes, 0) != kTag) fail("it does not start with the tag PIEH (202021.25)");
    const std::int64_t w = get<std::int32_t>(bytes, 4), h = get<std::int32_t>(bytes, 8);
    if (w < 1 || w > kMaxSide || h < 1 || h > kMaxSide) {
        fail("width and height must be in [1, " + std::to_string(kMaxSide) + "], found " +
             std::to_string(w) + " x " + std::to_string(h));
    }
    const std::uint64_t expected = kHeader + 8 * static_cast<std::uint64_t>(w) * h;
    if (bytes.size() != expected) {
        fail("a " + std::to_string(w) + " x " + std::to_string(h) + " field needs " +
             std::to_string(expected) + " bytes, the file has " + std::to_string(bytes.size()));
    }
    FlowField field;
    field.width = static_cast<int>(w);
    field.height = static_cast<int>(h);
    const std::size_t n = static_cast<std::size_t>(w) * h;
    field.u.resize(n);
    field.v.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const float a = get<float>(bytes, kHeader + 8 * i);
        const float b = get<float>(bytes, kHeader + 8 * i + 4);
        // Middlebury's unknown flow: either component above 1e9 in magnitude.
        const bool unknown = !(std::fabs(a) <= 1e9f) || !(std::fabs(b) <= 1e9f);
        field.u[i] = unknown ? std::numeric_limits<float>::quiet_NaN() : a;
        field.v[i] = unknown ? std::numeric_limits<float>::quiet_NaN() : b;
    }
    return field;
}

std::vector<std::uint16_t> kitti_flow_samples(std::span<const float> u, std::span<const float> v,
                                              std::span<const float> valid) {
    DS_CHECK(u.size() == v.size() && u.size() == valid.size(), "{}, {} and {} samples", u.size(),
             v.size(), valid.size());
    std::vector<std::uint16_t> out(3 * u.size(), 0);
    for (std::size_t i = 0; i < u.size(); ++i) {
        // 64 u + 2^15 must fit 16 bits: |u| < 512 px (NaN fails the test too).
        const bool ok = valid[i] != 0.0f && std::fabs(u[i]) < 512.0f && std::fabs(v[i]) < 512.0f;
        if (!ok) continue;
        const auto encode = [](float f) {
            return static_cast<std::uint16_t>(std::min(65535L, std::lround(f * 64.0 + 32768.0)));
        };
        out[3 * i] = encode(u[i]);
        out[3 * i + 1] = encode(v[i]);
        out[3 * i + 2] = 1;
    }
    return out;
}

}  // namespace depthsim::sim
