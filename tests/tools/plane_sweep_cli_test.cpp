// `depthsim estimate plane-sweep` as a user runs it, on three synthetic camera frames of
// a textured fronto-parallel plane (EXR + sidecar as the camera sensor writes them, the
// grey values computed in closed form), and its bad-input cases: one line, exit 2, no
// output.

#include "sim/exr_io.h"
#include "sim/frame.h"
#include "sim/lens_params.h"
#include "sim/pose.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using json = nlohmann::json;

constexpr int kW = 96;
constexpr int kH = 72;
constexpr double kF = 90.0;
constexpr double kPlaneZ = 1.5;

std::string quoted(const fs::path& p) {
    std::string out = "'";
    out += p.string();
    out += "'";
    return out;
}

// A camera frame at x = `x_m` looking down +z at the plane z = kPlaneZ, whose texture
// is a sum of sinusoids in (x, y); `raw` is DN of a 12-bit ADC.
void write_view(const fs::path& exr, double x_m) {
    const sim::Intrinsics k{kF, kF, (kW - 1) / 2.0, (kH - 1) / 2.0, 0.0};
    sim::Frame frame(kW, kH);
    auto raw = frame.add_uint("raw", "DN", "digital numbers");
    auto z = frame.add_float("Z", "m", "z-depth");
    for (int j = 0; j < kH; ++j) {
        for (int i = 0; i < kW; ++i) {
            const double x = x_m + (i - k.cx) / kF * kPlaneZ;
            const double y = (j - k.cy) / kF * kPlaneZ;
            const double two_pi = 2.0 * std::numbers::pi;
            const double value = 0.5 + 0.2 * std::sin(two_pi * x / 0.11) +
                                 0.15 * std::sin(two_pi * (y + 0.4 * x) / 0.13 + 0.7);
            raw[static_cast<std::size_t>(j) * kW + i] =
                static_cast<std::uint32_t>(std::lround(value * 4095.0));
            z[static_cast<std::size_t>(j) * kW + i] = static_cast<float>(kPlaneZ);
        }
    }
    sim::Mat4d pose = sim::Mat4d::Identity();
    pose(0, 3) = x_m;
    frame.metadata() = {{"sensor_type", "camera"},
                        {"width", kW},
                        {"height", kH},
                        {"intrinsics", sim::intrinsics_json(k)},
                        {"distortion", sim::distortion_json({})},
                        {"world_from_camera", sim::matrix4_json(pose)},
                        {"adc_max_dn", 4095}};
    sim::write_exr(frame, exr);
    fs::path sidecar = exr;
    sidecar.replace_extension(".json");
    std::ofstream(sidecar) << frame.metadata().dump(2);
}

std::vector<fs::path> files_in(const fs::path& dir) {
    std::vector<fs::path> out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir));
    }
    std::sort(out.begin(), out.end());
    return out;
}

class PlaneSweepCli : public ::testing::Test {
  protected:
    void SetUp() override {
        write_view(dir / "ref.exr", 0.0);
        write_view(dir / "right.exr", 0.08);
        write_view(dir / "left.exr", -0.08);
    }
    std::string views() const {
        return "--views " + quoted(dir / "ref.exr") + " " + quoted(dir / "right.exr") + " " +
               quoted(dir / "left.exr");
    }
    void expect_bad_input(const std::string& args, const std::string& message) {
        const std::vector<fs::path> before = files_in(dir.path());
        const CommandResult r = run_depthsim(args);
        EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
        EXPECT_THAT(r.err, StartsWith("error: ")) << args;
        EXPECT_THAT(r.err, HasSubstr(message)) << args;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_EQ(files_in(dir.path()), before) << "no output on bad input: " << args;
    }
    ScratchDir dir;
};

TEST_F(PlaneSweepCli, EstimatesThePlaneAndScoresIt) {
    const fs::path out = dir / "est/depth.exr";
    const CommandResult r =
        run_depthsim("estimate plane-sweep " + views() +
                     " --depth-min 0.8 --depth-max 4 --planes 64 --out " + quoted(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, StartsWith("depthsim: plane_sweep depth of "));
    EXPECT_THAT(r.out, HasSubstr("vs ground-truth Z: "));
    for (const char* f : {"est/depth.exr", "est/depth.json", "est/depth_preview.png"}) {
        EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
    }
    const sim::Frame estimate = sim::read_exr(out);
    const auto z = estimate.floats("Z");
    const auto valid = estimate.uints("valid");
    std::size_t scored = 0;
    double worst = 0.0;
    for (std::size_t p = 0; p < z.size(); ++p) {
        if (!valid[p]) continue;
        ++scored;
        worst = std::max(worst, std::fabs(z[p] - kPlaneZ));
    }
    // All but the window border and the strips only one side view sees.
    EXPECT_GT(scored, z.size() * 3 / 4);
    // One inverse-depth step is (1/0.8 - 1/4) / 63 = 0.016 /m, 3.6 cm at 1.5 m; DN
    // quantisation (1/4095) and bilinear resampling keep every pixel within a quarter step.
    EXPECT_LT(worst, 0.009);
    const json sidecar = json::parse(read_file(dir / "est/depth.json"));
    EXPECT_EQ(sidecar["estimator"], "plane_sweep");
    EXPECT_EQ(sidecar["error_vs_ground_truth"]["scored_pixels"], scored);
}

TEST_F(PlaneSweepCli, RefusesBadInput) {
    const std::string range = " --depth-min 0.8 --depth-max 4";
    expect_bad_input("estimate plane-sweep --views " + quoted(dir / "ref.exr") + range,
                     "--views: needs at least 2 frames, got 1");
    expect_bad_input("estimate plane-sweep " + views() + range + " --reference 3",
                     "--reference: must be in [0, 2], got 3");
    expect_bad_input("estimate plane-sweep " + views() + " --depth-min 2 --depth-max 1",
                     "--depth-max: must be > 2, got 1");
    expect_bad_input("estimate plane-sweep " + views() + range + " --normal 1,0",
                     "--normal 1,0: must be three numbers X,Y,Z");
    expect_bad_input("estimate plane-sweep " + views() + range + " --channel R",
                     "ref.exr: has no channel \"R\"");
    expect_bad_input("estimate plane-sweep " + views() + range + " --out " + quoted(dir / "x.png"),
                     "must be a file name ending in .exr");
    // A sidecar without intrinsics names the file and the key.
    json meta = json::parse(read_file(dir / "right.json"));
    meta.erase("intrinsics");
    std::ofstream(dir / "right.json") << meta.dump();
    expect_bad_input("estimate plane-sweep " + views() + range, "right.json: /intrinsics");
    expect_bad_input("estimate plane-sweep --views " + quoted(dir / "ref.exr") + " " +
                         quoted(dir / "missing.exr") + range,
                     "missing.exr");
}

}  // namespace
}  // namespace depthsim::testing
