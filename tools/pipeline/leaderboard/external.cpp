// External prediction folders (see external.h).

#include "tools/pipeline/leaderboard/external.h"

#include "sim/error.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <map>
#include <regex>
#include <set>

namespace depthsim::pipeline::leaderboard {

namespace fs = std::filesystem;
namespace scoring = estimators::scoring;

namespace {

const SuiteScene* find_scene(const Suite& suite, const std::string& name) {
    for (const SuiteScene& s : suite.scenes) {
        if (s.name == name) return &s;
    }
    return nullptr;
}

std::vector<std::string> scene_names(const Suite& suite) {
    std::vector<std::string> names;
    for (const SuiteScene& s : suite.scenes) names.push_back(s.name);
    return names;
}

// The frame index of a prediction file name <frame:06d>.<ext>, or -1 for another name.
std::int64_t frame_of(const fs::path& file) {
    static const std::regex pattern("([0-9]{6})\\.(pfm|exr|npy)");
    std::smatch m;
    const std::string name = file.filename().string();
    if (!std::regex_match(name, m, pattern)) return -1;
    std::int64_t frame = 0;
    const std::string digits = m[1].str();
    std::from_chars(digits.data(), digits.data() + digits.size(), frame);
    return frame;
}

// Checks every name first (so a malformed folder is reported before any file is read),
// then reads the files in name order.
void read_scene_folder(const fs::path& folder, const SuiteScene& scene, ExternalRow& row) {
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(folder)) entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());  // the same order (and first error) every run
    std::map<std::int64_t, fs::path> files;
    for (const fs::path& file : entries) {
        if (file.extension() == ".json") continue;
        const std::int64_t frame = frame_of(file);
        if (frame < 0 || !fs::is_regular_file(file)) {
            throw sim::UsageError(fmt::format(
                "--external {}={}: {}: expected prediction files named <frame:06d>.pfm, .exr "
                "or .npy (sidecars *.json are ignored)",
                row.name, row.dir.string(), file.string()));
        }
        if (frame >= scene.frames) {
            throw sim::UsageError(fmt::format(
                "--external {}={}: {}: frame {} is outside scene {}'s frames 0..{}", row.name,
                row.dir.string(), file.string(), frame, scene.name, scene.frames - 1));
        }
        if (!files.emplace(frame, file).second) {
            throw sim::UsageError(fmt::format("--external {}={}: {}: a second file for frame {}",
                                              row.name, row.dir.string(), file.string(), frame));
        }
    }
    auto& maps = row.maps[scene.name];
    for (const auto& [frame, file] : files) {
        scoring::ScoreMap map = scoring::read_score_map(file.string(), scene.kind, 1.0);
        if (map.width != scene.width || map.height != scene.height) {
            throw sim::ConfigError(
                file.string(), "",
                fmt::format("is {} x {}, the frames of scene {} are {} x {}", map.width, map.height,
                            scene.name, scene.width, scene.height));
        }
        maps.emplace(frame, std::move(map));
    }
}

}  // namespace

std::pair<std::string, fs::path> parse_external_spec(const std::string& spec) {
    const std::size_t eq = spec.find('=');
    const std::string name = eq == std::string::npos ? std::string() : spec.substr(0, eq);
    if (eq == std::string::npos || !std::regex_match(name, std::regex("[A-Za-z0-9_.-]+")) ||
        eq + 1 == spec.size()) {
        throw sim::UsageError(fmt::format(
            "--external {}: expected NAME=DIR with NAME of letters, digits and _ . -", spec));
    }
    return {name, fs::path(spec.substr(eq + 1))};
}

ExternalRow read_external(const std::string& name, const fs::path& dir, const Suite& suite) {
    ExternalRow row{name, dir, {}};
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
        throw sim::UsageError(fmt::format("--external {}={}: no such folder", name, dir.string()));
    }
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(dir)) entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());
    for (const fs::path& entry : entries) {
        const SuiteScene* scene = find_scene(suite, entry.filename().string());
        if (scene == nullptr || !fs::is_directory(entry, ec)) {
            throw sim::UsageError(fmt::format(
                "--external {}={}: {}: expected only folders named after the scenes of suite "
                "{}: {}",
                name, dir.string(), entry.filename().string(), suite.name,
                fmt::join(scene_names(suite), ", ")));
        }
        read_scene_folder(entry, *scene, row);
    }
    return row;
}

}  // namespace depthsim::pipeline::leaderboard
