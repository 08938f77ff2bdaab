// `depthsim render` refuses a scene whose sensors are estimated to need more memory than
// the limit, before allocating or writing anything, with the estimate in the message;
// --memory-limit moves the limit.

#include "sim/png_io.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace depthsim::testing {
namespace {

std::string camera_scene(int width, int height, const std::string& extra = "") {
    return R"({"objects": [{"shape": "sphere", "radius_m": 0.5,
                "transform": {"translation_m": [0, 0, 2]}}],
     "lights": [{"type": "point", "position_m": [0, 1, 0], "power_w": 10}],
     "sensors": [{"name": "cam", "type": "camera", "width": )" +
           std::to_string(width) + R"(, "height": )" + std::to_string(height) + extra +
           R"(, "intrinsics": {"hfov_deg": 60},
                  "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}}]})";
}

TEST(MemoryLimitCli, AHugeSensorIsRefusedWithItsEstimate) {
    ScratchDir dir;
    // 32768 x 32768 (the largest side allowed) at 230 B a pixel: 230 GiB.
    const auto scene = dir.write("scene.json", camera_scene(32768, 32768));
    expect_bad_input("render " + quoted(scene) + " --out " + quoted(dir / "out"),
                     "scene.json: /sensors/0: needs an estimated 230 GiB (one frame: image 100 "
                     "GiB, ground truth 130 GiB), above the memory limit of 16 GiB (raise it "
                     "with --memory-limit)",
                     dir.path());
}

TEST(MemoryLimitCli, TheOptionMovesTheLimit) {
    ScratchDir dir;
    // 320 x 240 at 100 B a pixel (image only): 7.3 MiB.
    const auto scene =
        dir.write("scene.json", camera_scene(320, 240, R"(, "ground_truth": false)"));
    expect_bad_input(
        "render " + quoted(scene) + " --out " + quoted(dir / "out") + " --memory-limit 4M",
        "needs an estimated 7.3 MiB (one frame: image 7.3 MiB), above the memory "
        "limit of 4.0 MiB",
        dir.path());
    const CommandResult ok = run_depthsim("render " + quoted(scene) + " --out " +
                                          quoted(dir / "out") + " --memory-limit 8M");
    EXPECT_EQ(ok.exit_code, 0) << ok.err;
    expect_bad_input(
        "render " + quoted(scene) + " --out " + quoted(dir / "bad") + " --memory-limit lots",
        "--memory-limit: must be a size such as 512M, 16G or 1.5T (powers of "
        "1024), got \"lots\"",
        dir.path());
}

// score, info and estimate take the option too: an input image whose decoded samples would
// pass it is refused before decoding.
TEST(MemoryLimitCli, ReadersRefuseAnImageAboveTheLimit) {
    ScratchDir dir;
    const auto png = dir / "map.png";
    sim::write_png(png, 512, 512, 1, std::vector<std::uint8_t>(512 * 512, 9));
    // 512 x 512 x (4 + 1) bytes: 1.25 MiB.
    const std::string refused = "map.png: cannot read image: decoding needs an estimated 1.2 MiB";
    expect_bad_input(
        "score --pred " + quoted(png) + " --gt " + quoted(png) + " --memory-limit 1M --no-store",
        refused, dir.path());
    expect_bad_input("info " + quoted(png) + " --memory-limit 1M", refused, dir.path());
    const CommandResult ok = run_depthsim("score --pred " + quoted(png) + " --gt " + quoted(png) +
                                          " --memory-limit 2M --no-store");
    EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

}  // namespace
}  // namespace depthsim::testing
