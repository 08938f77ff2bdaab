// Suite estimator entries: the registry name or family a suite gives becomes an estimator
// with its options, reading the right rendered files of each frame; entries that do not fit
// the scene are refused at their JSON path.

#include "tools/pipeline/leaderboard/suite_estimator.h"

#include "sim/error.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace depthsim::pipeline::leaderboard {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

SuiteScene scene_of(const std::string& sensor_type, estimators::MapKind kind) {
    SuiteScene s;
    s.name = "s";
    s.sensor = sensor_type == "stereo" ? "rig" : "cam";
    s.sensor_type = sensor_type;
    s.kind = kind;
    s.width = 64;
    s.height = 48;
    return s;
}

EstimatorSpec parse(const std::string& entry, const SuiteScene& scene) {
    const sim::Params block = sim::Params::root(nlohmann::json::parse(entry), "suite.json");
    return parse_estimator(block, scene, estimators::builtin_estimators());
}

std::string refusal(const std::string& entry, const SuiteScene& scene) {
    try {
        parse(entry, scene);
    } catch (const sim::ConfigError& e) {
        return e.what();
    }
    return "(taken)";
}

TEST(SuiteEstimator, StereoFamilyPicksTheMethodAndReadsTheRigViews) {
    const SuiteScene rig = scene_of("stereo", estimators::MapKind::kDisparity);
    const EstimatorSpec spec =
        parse(R"({"id": "b", "type": "stereo", "options": {"method": "bm", "max_disp": 8}})", rig);
    EXPECT_EQ(spec.info->name, "bm");
    EXPECT_EQ(spec.type, "stereo");
    EXPECT_EQ(spec.options.at("method"), "bm");
    EXPECT_EQ(spec.options.at("window_px"), 9);  // resolved defaults are recorded
    const estimators::EstimateInputs in = suite_inputs(spec, rig, "/f", 3);
    EXPECT_EQ(in.file("left"), fs::path("/f/rig/left/000003.exr"));
    EXPECT_EQ(in.file("right"), fs::path("/f/rig/right/000003.exr"));
}

TEST(SuiteEstimator, PlaneSweepViewsComeFromTheOptionsScoredViewFirst) {
    const SuiteScene rig = scene_of("stereo", estimators::MapKind::kDisparity);
    const EstimatorSpec spec = parse(R"({"id": "p", "type": "plane_sweep", "options": {
        "views": ["left", "right", "cam2"], "depth_min_m": 1, "depth_max_m": 8}})",
                                     rig);
    const estimators::EstimateInputs in = suite_inputs(spec, rig, "/f", 0);
    ASSERT_EQ(in.all("views").size(), 3u);
    EXPECT_EQ(in.all("views")[2], fs::path("/f/rig/cam2/000000.exr"));
    EXPECT_EQ(spec.options.at("views"), nlohmann::json({"left", "right", "cam2"}));
    EXPECT_FALSE(spec.options.contains("min_texture"));  // defaults of later keys: not recorded
    EXPECT_THAT(
        refusal(R"({"id": "p", "type": "plane_sweep", "options": {
        "views": ["right", "left"], "depth_min_m": 1, "depth_max_m": 8}})",
                rig),
        HasSubstr("/options: must make the estimate of the scored view rig/left/000000.exr, "
                  "not of rig/right/000000.exr"));
    EXPECT_THAT(refusal(R"({"id": "p", "type": "plane_sweep", "options": {
        "views": ["left"], "depth_min_m": 1, "depth_max_m": 8}})",
                        rig),
                HasSubstr("/options/views: must be an array of at least 2 rig view names"));
}

TEST(SuiteEstimator, PulsedReadsTheHistogramWhenTheCameraWroteOne) {
    const SuiteScene tof = scene_of("tof_pulsed", estimators::MapKind::kRange);
    const EstimatorSpec spec = parse(R"({"id": "t", "type": "tof", "options": {}})", tof);
    EXPECT_EQ(spec.info->name, "tof_pulsed");  // the family, by the scene's sensor
    const testing::ScratchDir dir;
    EXPECT_EQ(suite_inputs(spec, tof, dir.path(), 0).file("input"), dir / "cam/000000.exr");
    dir.write("cam/000000_histogram.exr", "");
    EXPECT_EQ(suite_inputs(spec, tof, dir.path(), 0).file("input"),
              dir / "cam/000000_histogram.exr");
}

TEST(SuiteEstimator, EntriesThatDoNotFitTheSceneAreRefusedAtTheirPath) {
    const SuiteScene rig = scene_of("stereo", estimators::MapKind::kDisparity);
    const SuiteScene tof = scene_of("tof_cw", estimators::MapKind::kRange);
    EXPECT_EQ(refusal(R"({"id": "s", "type": "sgm", "options": {"max_disp": 100}})", rig),
              "suite.json: /options/max_disp: must be in [1, 64] (the image width), got 100");
    EXPECT_THAT(refusal(R"({"id": "s", "type": "nosuch", "options": {}})", rig),
                HasSubstr("/type: must be an estimator or family: bm, sgm, asw, plane_sweep"));
    EXPECT_EQ(refusal(R"({"id": "s", "type": "sgm", "options": {"max_disp": 8}})", tof),
              "suite.json: /type: needs a stereo sensor, and sensor \"cam\" is tof_cw, got "
              "\"sgm\"");
    EXPECT_THAT(refusal(R"({"id": "s", "type": "stereo", "options": {"method": "x"}})", rig),
                HasSubstr("/options/method: must be one of bm, sgm, asw"));
    EXPECT_THAT(refusal(R"({"id": "S", "type": "sgm", "options": {"max_disp": 8}})", rig),
                HasSubstr("/id: must be lower-case letters, digits and _"));
    EXPECT_THAT(
        refusal(R"({"id": "s", "type": "sgm", "options": {"max_disp": 8, "paths": 4}})", rig),
        HasSubstr("/options: --paths: must be 8 or 5, got 4"));
}

}  // namespace
}  // namespace depthsim::pipeline::leaderboard
