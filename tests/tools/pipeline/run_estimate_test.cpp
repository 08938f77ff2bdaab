// Running an estimator from the command line's parameters: families choose their member,
// every error at a parameter names its flag, and the summary names what was made.

#include "tools/pipeline/run_estimate.h"

#include "sim/error.h"
#include "tests/support/constant_depth.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace depthsim::pipeline {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string refusal(const EstimateRequest& request) {
    try {
        run_estimate(estimators::builtin_estimators(), request);
    } catch (const sim::Error& e) {
        return e.what();
    }
    return "(taken)";
}

EstimateRequest stereo_request(nlohmann::json params) {
    EstimateRequest r;
    r.estimator = "sgm";
    r.inputs.files = {{"left", {"l.png"}}, {"right", {"r.png"}}};
    r.params = std::move(params);
    return r;
}

TEST(RunEstimate, ParameterErrorsNameTheirFlag) {
    EXPECT_EQ(refusal(stereo_request({{"max_disp", 8}, {"paths", 4}})),
              "--paths: must be 8 or 5, got 4");
    EXPECT_THAT(refusal(stereo_request({{"max_disp", "x"}})), HasSubstr("--max-disp: must be"));
    EXPECT_THAT(refusal(stereo_request({{"max_disp", 8}, {"lr_check", 3}})),
                HasSubstr("--no-lr-check: must be"));
    EstimateRequest no_name = stereo_request({{"max_disp", 8}});
    no_name.estimator = "sonar";
    EXPECT_EQ(refusal(no_name),
              "unknown estimator \"sonar\", expected one of: bm, sgm, asw, "
              "plane_sweep, structured_light, tof_cw, tof_pulsed");
    EstimateRequest png_out = stereo_request({{"max_disp", 8}});
    png_out.out = "d.png";
    EXPECT_EQ(refusal(png_out), "--out d.png: must be a file name ending in .exr or .pfm");
}

TEST(RunEstimate, FamiliesChooseTheirMember) {
    const testing::ScratchDir dir;
    EstimateRequest r;
    r.estimator = "tof";
    r.inputs.files["input"] = {dir / "f.exr"};
    dir.write("f.exr", "");
    dir.write("f.json", R"({"sensor_type": "tof_cw"})");
    EXPECT_EQ(chosen_estimator(estimators::builtin_estimators(), r).name, "tof_cw");
    r.params = {{"min_signal", 3}};
    EXPECT_EQ(refusal(r), "--min-signal: does not apply to tof_cw frames");
    dir.write("f.json", R"({"sensor_type": "camera"})");
    EXPECT_EQ(refusal(r), (dir / "f.json").string() +
                              ": /sensor_type: must be a frame type that estimate tof takes "
                              "(\"tof_cw\", \"tof_pulsed\"), got \"camera\"");
    EstimateRequest stereo = stereo_request({{"method", "asw"}});
    stereo.estimator = "stereo";
    EXPECT_EQ(chosen_estimator(estimators::builtin_estimators(), stereo).name, "asw");
    stereo.params = {{"method", "census"}};
    EXPECT_THAT(refusal(stereo), HasSubstr("--method: must be one of bm, sgm, asw"));
}

TEST(RunEstimate, WritesBesideTheReferenceAndSummarises) {
    const testing::ScratchDir dir;
    sim::Frame image(4, 3);
    image.add_float("R", "", "");
    sim::write_exr(image, dir / "img.exr");
    EstimateRequest r;
    r.estimator = "constant_depth";
    r.inputs.files["image"] = {dir / "img.exr"};
    r.params = {{"depth_m", 1.5}};
    const estimators::EstimatorRegistry registry =
        estimators::builtin_estimators().with(testing::kConstantDepth);
    const EstimateRun run = run_estimate(registry, r);
    const fs::path out = dir / "img_constant.exr";
    EXPECT_EQ(run.files, (std::vector<fs::path>{out, dir / "img_constant.json",
                                                dir / "img_constant_preview.png"}));
    EXPECT_EQ(summary_lines(run), "depthsim: constant_depth depth of " +
                                      (dir / "img.exr").string() +
                                      " (4 x 3, 12 valid pixels) into " + out.string() + ", " +
                                      (dir / "img_constant.json").string() + ", " +
                                      (dir / "img_constant_preview.png").string() + "\n");
    const nlohmann::json sidecar =
        nlohmann::json::parse(testing::read_file(dir / "img_constant.json"));
    EXPECT_EQ(sidecar.at("channels").at(0).at("name"), "Z");
    r.out = dir / "img.json";  // the input's sidecar
    EXPECT_THROW(run_estimate(registry, r), sim::UsageError);
}

}  // namespace
}  // namespace depthsim::pipeline
