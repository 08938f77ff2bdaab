#pragma once
// A digest of a leaderboard's output folder that ignores only what varies from run to run
// (the estimators' run times): every file under frames/ and predictions/ by its bytes,
// leaderboard.json without its "timing" key, and leaderboard.md / .html with their "ms"
// cells emptied. Two runs of the same suite by the same program give the same digest; a
// changed byte anywhere else changes it. Hashes are FNV-1a 64 (a change detector, not a
// cryptographic hash).

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <string>

namespace depthsim::testing {

/// FNV-1a 64 of `bytes`, as 16 hex digits.
std::string fnv1a64_hex(const std::string& bytes);

/// leaderboard.md with the cells of its " ms" columns emptied.
std::string markdown_without_times(const std::string& markdown);
/// leaderboard.html with its <td class="time"> cells emptied.
std::string html_without_times(const std::string& html);

/// {relative path: hash} of every file below `dir` (generic '/' paths), normalised as above.
nlohmann::json leaderboard_digest(const std::filesystem::path& dir);

}  // namespace depthsim::testing
