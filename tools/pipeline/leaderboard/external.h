#pragma once
// Predictions of an external algorithm, given as `--external NAME=DIR`: a folder laid out
// like the suite's frames,
//
//   DIR/<scene>/<frame:06d>.pfm | .exr | .npy
//
// one file per scene and frame, holding the map in the scene's kind: disparity (px, of the
// left view, x_right = x_left - d), depth (camera z-depth, m) or range (distance from the
// camera centre, m); a non-finite value (NaN or +-inf) means "no estimate". PNG is not
// accepted (its integer scale would be a guess). An EXR's channel is the kind's default
// ("disparity"; "depth" then "Z"; "range"); "F.exr" may not name another. Other files in a scene
// folder: *.json is ignored (sidecars); anything else is an error, as is a folder that is not a
// suite scene, two files for one frame, a frame index outside the scene's frames, or a map of the
// wrong size. A scene or frame with no file is "missing" in the tables (not an error).
//
// Every file is read when the row is parsed, before anything is rendered or written.

#include "estimators/scoring/score_map.h"
#include "tools/pipeline/leaderboard/suite.h"

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

namespace depthsim::pipeline::leaderboard {

struct ExternalRow {
    std::string name;
    std::filesystem::path dir;
    /// scene name -> frame -> the prediction read.
    std::map<std::string, std::map<std::int64_t, estimators::scoring::ScoreMap>> maps;
};

/// Parses "NAME=DIR" (NAME [A-Za-z0-9_.-]+); throws sim::UsageError naming --external.
std::pair<std::string, std::filesystem::path> parse_external_spec(const std::string& spec);

/// Reads every prediction in `dir` for `suite`; throws sim::UsageError for a malformed
/// folder and sim::IoError / sim::ConfigError (one line naming the file) for a bad file.
ExternalRow read_external(const std::string& name, const std::filesystem::path& dir,
                          const Suite& suite);

}  // namespace depthsim::pipeline::leaderboard
