// Ground truth and masks of a suite scene (see scene_truth.h).

#include "tools/pipeline/leaderboard/scene_truth.h"

namespace depthsim::pipeline::leaderboard {

namespace fs = std::filesystem;
namespace scoring = estimators::scoring;

namespace {

const char* truth_channel(scoring::MapKind kind) {
    switch (kind) {
        case scoring::MapKind::kDisparity:
            return "disparity";
        case scoring::MapKind::kDepth:
            return "Z";
        case scoring::MapKind::kRange:
            return "range";
        case scoring::MapKind::kFlow:
            return "flow";
    }
    return "";
}

}  // namespace

SceneTruth read_scene_truth(const SuiteScene& scene, const fs::path& frames_dir, std::int64_t frame,
                            const std::string& relative_name) {
    const fs::path file = truth_frame_path(scene, frames_dir, frame);
    SceneTruth truth;
    truth.gt =
        scoring::read_score_map(file.string() + ":" + truth_channel(scene.kind), scene.kind, 1.0);
    truth.gt.source = relative_name;
    // The suite's masks (nonocc, disc, proj_shadow, mpi) come from the ground truth alone;
    // the prediction make_mask() takes is only consulted for saturated and low_signal.
    const scoring::ScoreMap no_prediction;
    for (const std::string& name : scene.masks) {
        truth.masks.push_back(
            scoring::make_mask(name, truth.gt, no_prediction, scoring::MaskOptions{}));
    }
    return truth;
}

}  // namespace depthsim::pipeline::leaderboard
