#pragma once
// The memory a run may plan to use. Every allocation whose size comes from input (a
// scene's frame buffers, transients and histograms, a glTF accessor, a texture, an image
// read for scoring) is estimated first and refused above this limit, with the estimate in
// the message, instead of running the machine out of memory. `--memory-limit` sets it.

#include <cstdint>
#include <string>
#include <string_view>

namespace depthsim::sim {

/// The default limit: 16 GiB (documented in docs/errors.md#memory).
inline constexpr std::uint64_t kDefaultMemoryLimit = std::uint64_t{16} << 30;

/// The limit in force, bytes.
std::uint64_t memory_limit();

/// Sets the limit (bytes > 0) for the rest of the process.
void set_memory_limit(std::uint64_t bytes);

/// Parses a size: a number with an optional unit K, M, G or T (powers of 1024, "B" and
/// "iB" accepted after it: "512M", "32GiB", "1.5G"); throws UsageError naming `option`.
std::uint64_t parse_memory_size(std::string_view text, std::string_view option);

/// "3.2 GiB", "640 MiB", "12 KiB", "100 B".
std::string format_bytes(std::uint64_t bytes);

/// Throws ConfigError(file, json_path, ...) if `bytes` is above the limit: "needs an
/// estimated 30.1 GiB (WHAT), above the memory limit of 16 GiB (raise it with
/// --memory-limit)".
void check_memory_estimate(std::uint64_t bytes, const std::string& what, const std::string& file,
                           const std::string& json_path);

}  // namespace depthsim::sim
