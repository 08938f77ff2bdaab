// The `depthsim` program as a user runs it: the default render, determinism across
// thread counts, `info`, and every bad-input case (exit status 2, one line naming
// file, field and expectation, no output files).

#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

std::vector<fs::path> files_below(const fs::path& dir) {
    std::vector<fs::path> out;
    if (!fs::exists(dir)) return out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir));
    }
    std::sort(out.begin(), out.end());
    return out;
}

const char* kSmallScene = R"({
  "seed": 3,
  "frames": {"count": 3, "rate_hz": 10},
  "assets": [{"gltf": "box.glb", "transform": {"translation_m": [0, 0, 3]}}],
  "objects": [{"shape": "sphere", "radius_m": 0.4, "transform": {"translation_m": [0.8, 0, 2.5]}}],
  "lights": [{"type": "point", "position_m": [0, 1, 0], "power_w": 10}],
  "sensors": [{"name": "cam", "type": "camera", "width": 64, "height": 48,
               "intrinsics": {"fx": 50, "fy": 50, "cx": 31.5, "cy": 23.5},
               "distortion": {"k1": -0.27, "k2": -0.04, "p1": 0.0018, "p2": -0.0003, "k3": 0.24},
               "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}}]
})";

// A scratch folder holding scene.json (text given) and box.glb.
struct SceneDir {
    ScratchDir dir;
    fs::path scene;
    explicit SceneDir(const std::string& text = kSmallScene) {
        fs::copy_file(data_path("gltf/Box/glTF-Binary/Box.glb"), dir / "box.glb");
        scene = dir.write("scene.json", text);
    }
};

// Runs a command that must fail on bad input; checks the one-line message and that
// nothing was written.
void expect_bad_input(const std::string& args, const std::string& message, const fs::path& out) {
    const CommandResult r = run_depthsim(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, StartsWith("error: "));
    EXPECT_THAT(r.err, HasSubstr(message));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(out)) << "no output may be created on bad input";
}

TEST(Cli, DefaultSceneRendersAndSaysWhereFilesWent) {
    ScratchDir dir;
    const CommandResult r = run_depthsim("render --out '" + (dir / "out").string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr((dir / "out").string()));
    EXPECT_THAT(r.out, HasSubstr("000000.exr"));
    for (const char* name : {"cam/000000.exr", "cam/000000.json", "cam/000000_preview.png",
                             "cam/000000_depth_preview.png"}) {
        EXPECT_TRUE(fs::is_regular_file(dir / "out" / name)) << name;
    }
    // The Fox plays its Walk animation: nothing is left out, so nothing is warned about.
    EXPECT_THAT(r.err, ::testing::Not(HasSubstr("warning"))) << r.err;
}

TEST(Cli, OneAndTwoThreadsGiveIdenticalBytes) {
    SceneDir scene;
    ScratchDir out;
    for (const char* threads : {"1", "2"}) {
        const CommandResult r = run_depthsim("render '" + scene.scene.string() + "' --out '" +
                                             (out / threads).string() + "' --threads " + threads);
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    const auto one = files_below(out / "1");
    ASSERT_EQ(one, files_below(out / "2"));
    ASSERT_EQ(one.size(), 15u);  // 3 frames x (exr, json, 3 previews)
    for (const fs::path& f : one) {
        EXPECT_EQ(read_file(out / "1" / f), read_file(out / "2" / f)) << f;
    }
}

TEST(Cli, DefaultSceneIsDeterministicAcrossThreadCounts) {
    ScratchDir out;
    for (const char* threads : {"1", "2"}) {
        const CommandResult r =
            run_depthsim("render --out '" + (out / threads).string() + "' --threads " + threads);
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    for (const fs::path& f : files_below(out / "1")) {
        EXPECT_EQ(read_file(out / "1" / f), read_file(out / "2" / f)) << f;
    }
}

TEST(Cli, FramesRangeIsHalfOpenAndShardsCompose) {
    SceneDir scene;
    ScratchDir out;
    const std::string base = "render '" + scene.scene.string() + "' --out '";
    ASSERT_EQ(run_depthsim(base + (out / "all").string() + "'").exit_code, 0);
    ASSERT_EQ(run_depthsim(base + (out / "shards").string() + "' --frames 0:1").exit_code, 0);
    ASSERT_EQ(run_depthsim(base + (out / "shards").string() + "' --frames 1:").exit_code, 0);
    const auto all = files_below(out / "all");
    EXPECT_EQ(all, files_below(out / "shards"));
    for (const fs::path& f : all) {
        EXPECT_EQ(read_file(out / "all" / f), read_file(out / "shards" / f)) << f;
    }
    ASSERT_EQ(run_depthsim(base + (out / "one").string() + "' --frames 2").exit_code, 0);
    EXPECT_EQ(files_below(out / "one").front(), fs::path("cam/000002.exr"));
}

TEST(Cli, ShowsProgressOnATerminalOnly) {
    SceneDir scene;
    ScratchDir out;
    // `script` runs the command on a pseudo-terminal and records what it printed.
    const std::string command = "script -qec \"'" + std::string(DEPTHSIM_BINARY) + "' render '" +
                                scene.scene.string() + "' --out '" + (out / "tty").string() +
                                "'\" '" + (out / "typescript").string() + "' >/dev/null 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0);
    const std::string terminal = read_file(out / "typescript");
    EXPECT_THAT(terminal, HasSubstr("render: 1/3 (33%) frame 0 cam"));
    EXPECT_THAT(terminal, HasSubstr("render: 3/3 (100%)"));
    // Not a terminal: no progress line on stderr.
    const CommandResult piped = run_depthsim("render '" + scene.scene.string() + "' --out '" +
                                             (out / "piped").string() + "'");
    ASSERT_EQ(piped.exit_code, 0);
    EXPECT_THAT(piped.err, ::testing::Not(HasSubstr("render: ")));
}

TEST(Cli, SidecarDescribesTheFrame) {
    SceneDir scene;
    ScratchDir out;
    ASSERT_EQ(run_depthsim("render '" + scene.scene.string() + "' --out '" + out.path().string() +
                           "' --frames 1 --seed 11")
                  .exit_code,
              0);
    const auto meta = nlohmann::json::parse(read_file(out / "cam/000001.json"));
    EXPECT_EQ(meta["width"], 64);
    EXPECT_EQ(meta["height"], 48);
    EXPECT_EQ(meta["intrinsics"]["fx"], 50.0);
    EXPECT_EQ(meta["distortion"]["k1"], -0.27);
    EXPECT_EQ(meta["world_from_camera"].size(), 4u);
    EXPECT_EQ(meta["world_from_camera"][3], nlohmann::json::parse("[0.0, 0.0, 0.0, 1.0]"));
    EXPECT_EQ(meta["seed"], 11);
    EXPECT_EQ(meta["frame"], 1);
    EXPECT_DOUBLE_EQ(meta["time_s"].get<double>(), 0.1);
    EXPECT_EQ(meta["program"]["name"], "depthsim");
    EXPECT_EQ(meta["sensor"]["name"], "cam");
    EXPECT_EQ(meta["sensor"]["distortion"]["k6"], 0.0);  // resolved: defaults filled in
    std::vector<std::string> channels;
    for (const auto& c : meta["channels"]) channels.push_back(c["name"]);
    EXPECT_THAT(channels, ::testing::ElementsAre("R", "G", "B", "NIR", "raw", "electrons_mean", "Z",
                                                 "range", "P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z",
                                                 "u", "v", "instance", "material"));
    EXPECT_EQ(meta["instances"][0]["id"], 1);
}

TEST(Cli, InfoListsChannelsAndMetadata) {
    SceneDir scene;
    ScratchDir out;
    ASSERT_EQ(run_depthsim("render '" + scene.scene.string() + "' --out '" + out.path().string() +
                           "' --frames 0")
                  .exit_code,
              0);
    const CommandResult r = run_depthsim("info '" + (out / "cam/000000.exr").string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("64 x 48, 18 channels"));
    EXPECT_THAT(r.out, ::testing::ContainsRegex("\nZ +float32 +m "));
    EXPECT_THAT(r.out, ::testing::ContainsRegex("\ninstance +uint32 +id "));
    EXPECT_THAT(r.out, ::testing::ContainsRegex("\nraw +uint32 +DN "));
    EXPECT_THAT(r.out, HasSubstr("\"intrinsics\""));
}

TEST(CliErrors, InfoOnMissingOrCorruptFile) {
    ScratchDir dir;
    expect_bad_input("info '" + (dir / "nope.exr").string() + "'", "nope.exr: cannot read",
                     dir / "out");
    dir.write("bad.exr", "not an exr");
    expect_bad_input("info '" + (dir / "bad.exr").string() + "'", "bad.exr: cannot read EXR",
                     dir / "out");
}

class CliBadScene : public ::testing::Test {
  protected:
    // Renders `text` as scene.json and expects `message` after "error: <scene>: ".
    void expect_error(const std::string& text, const std::string& message) {
        SceneDir scene(text);
        expect_bad_input(
            "render '" + scene.scene.string() + "' --out '" + (scene.dir / "out").string() + "'",
            scene.scene.string() + ": " + message, scene.dir / "out");
    }
    static std::string replace(std::string text, const std::string& from, const std::string& to) {
        const std::size_t at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        return text.replace(at, from.size(), to);
    }
};

TEST_F(CliBadScene, MalformedJson) {
    expect_error("{\n  \"seed\": 3,\n  \"objects\": [\n}\n", "malformed JSON at line 4, column 1");
}

TEST_F(CliBadScene, UnknownKey) {
    expect_error(replace(kSmallScene, "\"radius_m\"", "\"radius\""),
                 "/objects/0/radius_m: is required (found unknown key \"radius\")");
    expect_error(replace(kSmallScene, "\"lights\"", "\"light\""),
                 "/light: unknown key, expected one of:");
    expect_error(replace(kSmallScene, "\"rate_hz\": 10", "\"rate_hz\": 10, \"fps\": 2"),
                 "/frames/fps: unknown key, expected one of: count, rate_hz");
}

TEST_F(CliBadScene, MissingAsset) {
    expect_error(replace(kSmallScene, "box.glb", "missing.glb"),
                 "/assets/0/gltf: cannot load \"missing.glb\": file not found");
}

TEST_F(CliBadScene, UnreadableAsset) {
    SceneDir scene(replace(kSmallScene, "box.glb", "folder.glb"));
    fs::create_directories(scene.dir / "folder.glb");  // exists, but cannot be read as a file
    const CommandResult r = run_depthsim("render '" + scene.scene.string() + "' --out '" +
                                         (scene.dir / "out").string() + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_THAT(r.err, HasSubstr("/assets/0/gltf: cannot load \"folder.glb\""));
    EXPECT_FALSE(fs::exists(scene.dir / "out"));
}

TEST_F(CliBadScene, InvalidGltf) {
    SceneDir scene(replace(kSmallScene, "box.glb", "broken.glb"));
    scene.dir.write("broken.glb", "glTF but not really");
    const CommandResult r = run_depthsim("render '" + scene.scene.string() + "' --out '" +
                                         (scene.dir / "out").string() + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_THAT(r.err, HasSubstr("/assets/0/gltf: cannot load \"broken.glb\": "));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(scene.dir / "out"));
}

TEST_F(CliBadScene, NonPositiveSize) {
    expect_error(replace(kSmallScene, "\"radius_m\": 0.4", "\"radius_m\": 0"),
                 "/objects/0/radius_m: must be > 0, got 0");
}

TEST_F(CliBadScene, NonPositiveIntrinsics) {
    expect_error(replace(kSmallScene, "\"fx\": 50", "\"fx\": -5"),
                 "/sensors/0/intrinsics/fx: must be > 0, got -5");
}

TEST_F(CliBadScene, NonFiniteIntrinsics) {
    expect_error(replace(kSmallScene, "\"cy\": 23.5", "\"cy\": -1e500"),
                 "/sensors/0/intrinsics/cy: must be a finite number, got '-1e500'");
}

TEST_F(CliBadScene, UnknownSensorType) {
    expect_error(replace(kSmallScene, "\"type\": \"camera\"", "\"type\": \"lidar\""),
                 "/sensors/0/type: unknown sensor type, expected one of \"camera\", \"stereo\", "
                 "\"tof_cw\", \"tof_pulsed\", \"structured_light\", got \"lidar\"");
}

TEST_F(CliBadScene, DuplicateSensorName) {
    const std::string sensor = R"({"name": "cam", "type": "camera", "width": 8, "height": 8,
        "intrinsics": {"fx": 5, "fy": 5, "cx": 3.5, "cy": 3.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}})";
    expect_error(replace(kSmallScene, "\"sensors\": [", "\"sensors\": [" + sensor + ", "),
                 "/sensors/1/name: must be unique (also used by /sensors/0), got \"cam\"");
}

TEST(CliErrors, MissingSceneFile) {
    ScratchDir dir;
    expect_bad_input(
        "render '" + (dir / "nope.json").string() + "' --out '" + (dir / "out").string() + "'",
        "nope.json: cannot read: No such file or directory", dir / "out");
}

TEST(CliErrors, BadFramesAndThreads) {
    SceneDir scene;
    const std::string base =
        "render '" + scene.scene.string() + "' --out '" + (scene.dir / "out").string() + "' ";
    expect_bad_input(base + "--frames 2:1", "--frames 2:1: expected A:B", scene.dir / "out");
    expect_bad_input(base + "--frames 0:9", "B <= 3 (the scene's frames.count)", scene.dir / "out");
    expect_bad_input(base + "--frames x", "--frames x: expected", scene.dir / "out");
    expect_bad_input(base + "--threads 0", "--threads", scene.dir / "out");
    expect_bad_input(base + "--seed -1", "--seed", scene.dir / "out");
}

TEST(CliErrors, UnknownSubcommandOrOption) {
    ScratchDir dir;
    expect_bad_input("frobnicate", "unknown command \"frobnicate\", expected one of: render, info",
                     dir / "out");
    expect_bad_input("render --colour red", "--colour", dir / "out");
}

}  // namespace
}  // namespace depthsim::testing
