#pragma once
// Shared by the libFuzzer targets in tests/fuzz: the readers take paths, so each input is
// written to a file in a per-process scratch folder, and the outcome is judged alike
// everywhere. A clean rejection is a sim::Error other than InternalError (ConfigError,
// IoError, UsageError, scenes::AssetError); an InternalError (a failed DS_CHECK) or any other
// exception escapes, and libFuzzer reports it as a crash, as it does a sanitizer report.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string_view>

namespace depthsim::fuzz {

/// The scratch folder of this process (created on first use, removed at exit).
const std::filesystem::path& scratch_dir();

/// Writes `size` bytes at `data` to scratch_dir() / name and returns the path.
std::filesystem::path write_input(std::string_view name, const std::uint8_t* data,
                                  std::size_t size);

/// Runs `read`, returning normally when it succeeds or throws a sim::Error that is not an
/// InternalError; anything else is rethrown (a finding).
void expect_clean(const std::function<void()>& read);

}  // namespace depthsim::fuzz
