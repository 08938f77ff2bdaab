#include "sim/memory_limit.h"

#include "sim/error.h"

#include <fmt/format.h>

#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>

namespace depthsim::sim {

namespace {

std::atomic<std::uint64_t> g_limit{kDefaultMemoryLimit};

}  // namespace

std::uint64_t memory_limit() { return g_limit.load(std::memory_order_relaxed); }

void set_memory_limit(std::uint64_t bytes) {
    DS_CHECK(bytes > 0, "memory limit 0");
    g_limit.store(bytes, std::memory_order_relaxed);
}

std::uint64_t parse_memory_size(std::string_view text, std::string_view option) {
    const auto refuse = [&] {
        return UsageError(
            fmt::format("{}: must be a size such as 512M, 16G or 1.5T (powers of 1024), got \"{}\"",
                        option, text));
    };
    double number = 0.0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), number);
    if (ec != std::errc() || !(number > 0.0)) throw refuse();
    std::string unit(end, text.data() + text.size());
    for (char& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (unit.size() > 1 && unit.ends_with("IB")) unit.resize(unit.size() - 2);
    if (unit.size() > 1 && unit.back() == 'B') unit.pop_back();
    int shift = 0;
    if (unit.empty() || unit == "B") {
        shift = 0;
    } else if (unit == "K") {
        shift = 10;
    } else if (unit == "M") {
        shift = 20;
    } else if (unit == "G") {
        shift = 30;
    } else if (unit == "T") {
        shift = 40;
    } else {
        throw refuse();
    }
    const double bytes = std::ldexp(number, shift);
    if (!(bytes >= 1.0) || bytes > 0x1p63) throw refuse();
    return static_cast<std::uint64_t>(bytes);
}

std::string format_bytes(std::uint64_t bytes) {
    constexpr const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    double value = static_cast<double>(bytes);
    int unit = 0;
    while (value >= 1024.0 && unit < 6) {
        value /= 1024.0;
        ++unit;
    }
    if (unit == 0) return fmt::format("{} B", bytes);
    return value < 10.0 ? fmt::format("{:.1f} {}", value, kUnits[unit])
                        : fmt::format("{:.0f} {}", value, kUnits[unit]);
}

void check_memory_estimate(std::uint64_t bytes, const std::string& what, const std::string& file,
                           const std::string& json_path) {
    if (bytes <= memory_limit()) return;
    throw ConfigError(file, json_path,
                      fmt::format("needs an estimated {} ({}), above the memory limit of {} "
                                  "(raise it with --memory-limit)",
                                  format_bytes(bytes), what, format_bytes(memory_limit())));
}

}  // namespace depthsim::sim
