#pragma once
// SCRATCH (score-report only, deleted before merging score-core): the few declarations of the
// shared scoring contract (/tmp/prompts/scoring_contract.md) the report needs, until score-core
// commits estimators/scoring/score_map.h and score.h.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace depthsim::estimators::scoring {

enum class MapKind { kDepth, kRange, kDisparity };
inline std::string to_string(MapKind kind) {
    return kind == MapKind::kDepth ? "depth" : kind == MapKind::kRange ? "range" : "disparity";
}

struct ScoreMap {
    int width = 0;
    int height = 0;
    std::vector<float> values;
    std::string source;
    nlohmann::json sidecar;
};

struct ScoreResult {
    nlohmann::json json;
    std::vector<float> signed_error;
    std::string csv_header, csv_row;
};

}  // namespace depthsim::estimators::scoring
