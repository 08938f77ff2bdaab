#pragma once
// A leaderboard suite: a fixed, versioned list of scenes, each scored on one sensor with a
// set of built-in estimators. The manifest is scenes/builtin/suites/<name>/suite.json (or
// any suite.json given by path); its scene files sit beside it.
//
// Manifest keys (every one checked; unknown keys are errors):
//   name          string, the suite's name ("v1")
//   version       integer >= 1; bumped whenever a scene, sensor or option changes
//   description   string (optional)
//   scenes        array of scene entries:
//     name        [a-z0-9_]+, unique: names the output folders and the table columns
//     file        scene file, relative to the manifest
//     sensor      name of the scored sensor in that file; for a stereo rig the left view
//     kind        "disparity" (stereo rigs, px), "depth" (z-depth, m) or "range" (m)
//     main_mask   mask the table's numbers are computed on ("all" or one of masks)
//     masks       further masks scored into the JSON: nonocc, disc, proj_shadow, mpi
//     estimators  array of {id, type, options}: id [a-z0-9_]+ (the table row), type an
//                 estimator of the registry or a family (estimators/registry.h), options
//                 its parameter block (see suite_estimator.h)
//
// Errors: sim::ConfigError naming the manifest, the JSON path and what was expected.

#include "estimators/estimator.h"
#include "estimators/registry.h"
#include "estimators/scoring/score_map.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace depthsim::pipeline::leaderboard {

/// One estimator run on one scene, built from its entry.
struct EstimatorSpec {
    std::string id;
    std::string type;  ///< as the manifest names it: an estimator or a family
    const estimators::EstimatorInfo* info = nullptr;  ///< the estimator chosen
    std::shared_ptr<const estimators::Estimator> estimator;
    /// Input name -> the rig views the entry names for it; absent: the input's default.
    std::map<std::string, std::vector<std::string>> views;
    nlohmann::json options;  ///< the options as resolved, for leaderboard.json
};

/// One scene of a suite.
struct SuiteScene {
    std::string name;
    std::filesystem::path file;  ///< the scene file (absolute)
    std::string sensor;
    std::string sensor_type;  ///< the sensor block's "type"
    estimators::scoring::MapKind kind = estimators::scoring::MapKind::kDisparity;
    std::string main_mask = "all";
    std::vector<std::string> masks;
    std::vector<EstimatorSpec> estimators;
    int width = 0;  ///< the sensor's image size, px
    int height = 0;
    std::int64_t frames = 1;  ///< the scene file's frames.count
};

struct Suite {
    std::string name;
    int version = 1;
    std::string description;
    std::filesystem::path manifest;
    std::vector<SuiteScene> scenes;
};

/// The built-in suites (folder names under scenes/builtin/suites/), sorted.
std::vector<std::string> builtin_suites();

/// The manifest of `name_or_path`: a built-in suite name, or a path to a suite.json.
/// Throws sim::UsageError naming --suite and the built-in suites when there is none.
std::filesystem::path suite_manifest(const std::string& name_or_path);

/// Reads and validates the manifest (and the sensor blocks it refers to), building its
/// estimators from `registry`.
Suite load_suite(const std::filesystem::path& manifest,
                 const estimators::EstimatorRegistry& registry);

/// The rendered frame the scene is scored on, under the render folder `frames_dir`:
/// <sensor>/left/<frame>.exr for stereo rigs, <sensor>/<frame>.exr otherwise.
std::filesystem::path truth_frame_path(const SuiteScene& scene,
                                       const std::filesystem::path& frames_dir, std::int64_t frame);

}  // namespace depthsim::pipeline::leaderboard
