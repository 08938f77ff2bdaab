// Each sensor's memory estimate (Sensor::memory_estimate, sensors/memory_estimate.h)
// against what `depthsim render` really takes: the growth of the child's peak resident
// size between the example at its own resolution and at 9 or more times its pixels,
// where the fixed part of the process (libraries, Embree, the scene) cancels.

#include "sensors/registry.h"
#include "sim/params.h"
#include "tests/support/child_process.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace depthsim::testing {
namespace {

using json = nlohmann::json;

struct Case {
    const char* name;
    const char* scene;  // below the repository root
    json overrides;     // merged into the sensor block
};

json scaled(json scene, const json& overrides, int k) {
    json& sensor = scene["sensors"][0];
    sensor.merge_patch(overrides);
    sensor["width"] = sensor["width"].get<int>() * k;
    sensor["height"] = sensor["height"].get<int>() * k;
    sensor["render"]["samples_per_pixel"] = 1;  // the time, not the memory, depends on it
    scene["frames"] = {{"count", 1}, {"rate_hz", 10}};
    return scene;
}

std::uint64_t estimate_of(const json& scene) {
    return sensors::make_sensor(sim::Params::root(scene, "s.json").objects("sensors")[0])
        ->memory_estimate()
        .total();
}

std::int64_t peak_rss(const ScratchDir& dir, const json& scene, const std::string& name) {
    const auto path = dir.write(name + ".json", scene.dump());
    const ChildResult r = run_child(
        {"render", path.string(), "--out", (dir / (name + "_out")).string(), "--threads", "2"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.max_rss_bytes;
}

class MemoryEstimate : public ::testing::TestWithParam<Case> {};

TEST_P(MemoryEstimate, IsWithinAFactorOfTheMeasuredGrowth) {
    const Case& c = GetParam();
    const json example = json::parse(read_file(source_path(c.scene)));
    ScratchDir dir;
    // At least 3 x 3 times the pixels, and at least about 300 000 of them, so that the
    // growth is tens of megabytes, far above the resident size's noise.
    const json& sensor = example["sensors"][0];
    const double pixels = sensor["width"].get<double>() * sensor["height"].get<double>();
    const int k = std::max(3, static_cast<int>(std::ceil(std::sqrt(300000.0 / pixels))));
    const json small = scaled(example, c.overrides, 1);
    const json large = scaled(example, c.overrides, k);
    const double estimated = double(estimate_of(large)) - double(estimate_of(small));
    const double measured = double(peak_rss(dir, large, "large") - peak_rss(dir, small, "small"));
    // The estimate guards against running out of memory, so it may be generous: at most
    // 1.6x what is taken (the per-part coefficients are rounded up, and a stereo rig's two
    // views, or a camera's image and ground truth, do not peak together). It must not be
    // low by more than 25 % (allocator and page granularity, EXR encoding buffers).
    EXPECT_GT(estimated, 0.75 * measured)
        << "estimated " << estimated << " B, measured " << measured << " B";
    EXPECT_LT(estimated, 1.6 * measured)
        << "estimated " << estimated << " B, measured " << measured << " B";
}

INSTANTIATE_TEST_SUITE_P(
    Sensors, MemoryEstimate,
    ::testing::Values(
        Case{"camera", "examples/minimal.json", json::object()},
        Case{"camera_image_only", "examples/minimal.json", {{"ground_truth", false}}},
        Case{"stereo", "examples/stereo_textures.json", json::object()},
        Case{"structured_light", "examples/structured_light_box.json", json::object()},
        Case{"tof_cw", "examples/tof_room_corner.json", json::object()},
        Case{"tof_cw_no_transient", "examples/tof_room_corner.json", {{"transient", nullptr}}},
        Case{"tof_gated", "scenes/builtin/suites/smoke/tof_gated_corner.json", json::object()},
        Case{"tof_direct", "scenes/builtin/suites/v1/tof_direct_long_range.json", {{"bins", 64}}}),
    [](const auto& test_case) { return std::string(test_case.param.name); });

}  // namespace
}  // namespace depthsim::testing
