#pragma once
// The inputs that once made a fuzz target fail (tests/fuzz/regressions/<target>/), for the
// unit tests that feed each one to its reader and expect a clean error.

#include "sim/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace depthsim::testing {

/// The path of tests/fuzz/regressions/<target>/<name>.
inline std::filesystem::path fuzz_regression(const std::string& target, const std::string& name) {
    return std::filesystem::path(DEPTHSIM_SOURCE_DIR) / "tests/fuzz/regressions" / target / name;
}

/// Every file in tests/fuzz/regressions/<target>/ (none if there is no such folder), sorted.
inline std::vector<std::filesystem::path> fuzz_regressions(const std::string& target) {
    const std::filesystem::path dir =
        std::filesystem::path(DEPTHSIM_SOURCE_DIR) / "tests/fuzz/regressions" / target;
    std::vector<std::filesystem::path> files;
    if (!std::filesystem::is_directory(dir)) return files;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.is_regular_file()) files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

/// Checks that `read()` returns or throws a sim::Error other than InternalError, as the fuzz
/// targets require (tests/fuzz/README.md); `input` names the file in the failure message.
template <typename F>
void expect_clean_outcome(const std::filesystem::path& input, F&& read) {
    SCOPED_TRACE(input.string());
    try {
        read();
    } catch (const sim::InternalError& e) {
        ADD_FAILURE() << "InternalError: " << e.what();
    } catch (const sim::Error&) {
        // a clean rejection
    }
}

}  // namespace depthsim::testing
