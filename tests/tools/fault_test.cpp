// Faults while `depthsim render` runs: a full disk, an output folder that cannot be
// created, inputs replaced while it runs, SIGTERM and SIGINT. After each: the documented
// exit status (docs/errors.md), no partial file under a final name, no temporary left
// behind, and a rerun that completes with the same bytes as an undisturbed run.

#include "sim/frame_io.h"
#include "tests/support/child_process.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <chrono>
#include <csignal>
#include <regex>
#include <thread>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// Frames of a few tens of milliseconds each, so that a signal sent once the first frame
// exists arrives while later ones render.
std::string scene_text(int frames, double ball_x = 0.0) {
    return R"({
  "seed": 5,
  "frames": {"count": )" +
           std::to_string(frames) + R"(, "rate_hz": 10},
  "assets": [{"gltf": "box.glb", "transform": {"translation_m": [-0.6, 0, 3]}}],
  "objects": [{"shape": "plane", "size_m": [6, 4], "transform": {"translation_m": [0, 0, 4]}},
              {"shape": "sphere", "radius_m": 0.4, "transform": {"translation_m": [)" +
           std::to_string(ball_x) + R"(, 0, 2.5]}}],
  "lights": [{"type": "point", "position_m": [0, 1, 0], "power_w": 10}],
  "sensors": [{"name": "cam", "type": "camera", "width": 160, "height": 120,
               "intrinsics": {"hfov_deg": 60}, "render": {"samples_per_pixel": 16},
               "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}}]
})";
}

struct SceneDir {
    ScratchDir dir;
    fs::path scene;
    explicit SceneDir(int frames) {
        fs::copy_file(data_path("gltf/Box/glTF-Binary/Box.glb"), dir / "box.glb");
        scene = dir.write("scene.json", scene_text(frames));
    }
};

// Regular files below `dir` whose names start with "." (AtomicFile's temporaries).
std::vector<fs::path> temporaries(const fs::path& dir) {
    std::vector<fs::path> out;
    if (!fs::exists(dir)) return out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (e.path().filename().string().starts_with(".")) out.push_back(e.path());
    }
    return out;
}

// Every file below `dir`, relative, with its bytes.
std::map<fs::path, std::string> contents(const fs::path& dir) {
    std::map<fs::path, std::string> out;
    if (!fs::exists(dir)) return out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (e.is_regular_file()) out[fs::relative(e.path(), dir)] = read_file(e.path());
    }
    return out;
}

// Waits (up to a minute) until `path` exists.
bool wait_for(const fs::path& path) {
    for (int i = 0; i < 6000; ++i) {
        if (fs::exists(path)) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
}

std::vector<std::string> render_args(const SceneDir& s, const fs::path& out) {
    return {"render", s.scene.string(), "--out", out.string(), "--threads", "2"};
}

class SignalTest : public ::testing::TestWithParam<int> {};

TEST_P(SignalTest, StopsCleanlyAndTheRestRendersTheSameBytes) {
    const int signal = GetParam();
    constexpr int kFrames = 12;
    SceneDir s(kFrames);
    const fs::path out = s.dir / "out";
    ChildProcess child(render_args(s, out));
    ASSERT_TRUE(wait_for(out / "cam" / (sim::frame_stem(0) + ".json")));
    child.signal(signal);
    const ChildResult r = child.wait();
    // 128 + the signal: 143 for SIGTERM, 130 for SIGINT.
    EXPECT_EQ(r.exit_code, 128 + signal) << r.err;
    const std::string name = signal == SIGTERM ? "SIGTERM" : "SIGINT";
    EXPECT_THAT(r.err, HasSubstr("depthsim: interrupted by " + name + " at frame ")) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(temporaries(out).empty()) << temporaries(out).front();

    // The message names the first frame not written, and every frame before it is whole.
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.err, m, std::regex("--frames ([0-9]+):12 renders the rest")))
        << r.err;
    const int stopped = std::stoi(m[1]);
    ASSERT_GT(stopped, 0);
    ASSERT_LT(stopped, kFrames) << "the render ended before the signal arrived";
    for (int f = 0; f < kFrames; ++f) {
        for (const char* ext : {".exr", ".json", "_preview.png"}) {
            EXPECT_EQ(fs::exists(out / "cam" / (sim::frame_stem(f) + ext)), f < stopped)
                << "frame " << f << ext;
        }
    }

    // Finishing the run gives the bytes of an undisturbed one.
    const ChildResult rest = run_child({"render", s.scene.string(), "--out", out.string(),
                                        "--frames", std::to_string(stopped) + ":"});
    ASSERT_EQ(rest.exit_code, 0) << rest.err;
    const fs::path reference = s.dir / "reference";
    ASSERT_EQ(run_child(render_args(s, reference)).exit_code, 0);
    EXPECT_EQ(contents(out), contents(reference));
}

INSTANTIATE_TEST_SUITE_P(Signals, SignalTest, ::testing::Values(SIGTERM, SIGINT),
                         [](const auto& info) {
                             return std::string(info.param == SIGTERM ? "SIGTERM" : "SIGINT");
                         });

// A 300 kB tmpfs as the output folder when this process may mount one (root), else a
// file-size limit on the child (writes then fail with EFBIG instead of ENOSPC: the same
// path through the code).
class SmallDisk {
  public:
    explicit SmallDisk(const fs::path& dir) : m_dir(dir) {
        fs::create_directories(dir);
        m_mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=300k") == 0;
    }
    ~SmallDisk() {
        if (m_mounted) ::umount(m_dir.c_str());
    }
    bool mounted() const { return m_mounted; }
    ChildOptions options() const {
        ChildOptions o;
        if (!m_mounted) o.max_file_bytes = 300 * 1024;
        return o;
    }
    // Makes room: a larger tmpfs, or no file-size limit.
    void grow() {
        if (m_mounted) ::mount("tmpfs", m_dir.c_str(), "tmpfs", MS_REMOUNT, "size=64m");
    }

  private:
    fs::path m_dir;
    bool m_mounted = false;
};

TEST(FaultTest, AFullDiskExitsOneAndLeavesOnlyWholeFrames) {
    SceneDir s(3);
    const fs::path out = s.dir / "small";
    SmallDisk disk(out);
    const ChildResult r = run_child(render_args(s, out), disk.options());
    EXPECT_EQ(r.exit_code, 1) << r.err;  // an output failure, not bad input (2)
    EXPECT_THAT(r.err, StartsWith("error: "));
    EXPECT_THAT(r.err, HasSubstr(": cannot write"));
    EXPECT_THAT(r.err, HasSubstr(disk.mounted() ? "No space left on device" : "File too large"));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(temporaries(out).empty()) << temporaries(out).front();
    // Whatever frames are there are whole: each with its three files.
    for (int f = 0; f < 3; ++f) {
        const fs::path stem = out / "cam" / sim::frame_stem(f);
        const bool json = fs::exists(stem.string() + ".json");
        EXPECT_EQ(fs::exists(stem.string() + ".exr"), json) << f;
        EXPECT_EQ(fs::exists(stem.string() + "_preview.png"), json) << f;
    }
    disk.grow();
    const ChildResult rerun = run_child(render_args(s, out));
    ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
    const fs::path reference = s.dir / "reference";
    ASSERT_EQ(run_child(render_args(s, reference)).exit_code, 0);
    EXPECT_EQ(contents(out), contents(reference));
}

TEST(FaultTest, AnOutputFolderThatCannotBeCreatedExitsOne) {
    SceneDir s(1);
    const fs::path file = s.dir.write("not_a_folder", "x");
    const ChildResult r = run_child(render_args(s, file / "out"));
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_THAT(r.err, StartsWith("error: "));
    EXPECT_THAT(r.err, HasSubstr("cannot create directory"));
    EXPECT_THAT(r.err, HasSubstr((file / "out").string()));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(read_file(file), "x");
}

// The scene file and its glTF are read once, whole, before the first frame: replacing
// them while frames render changes nothing, and replacing them by other content between
// runs is seen by the next run.
TEST(FaultTest, InputsReplacedWhileRenderingDoNotChangeTheRun) {
    constexpr int kFrames = 8;
    SceneDir s(kFrames);
    const fs::path reference = s.dir / "reference";
    ASSERT_EQ(run_child(render_args(s, reference)).exit_code, 0);
    const fs::path out = s.dir / "out";
    ChildProcess child(render_args(s, out));
    ASSERT_TRUE(wait_for(out / "cam" / (sim::frame_stem(0) + ".json")));
    // Replaced the way editors and downloads do: a new file renamed over the old one.
    fs::rename(s.dir.write("scene.new", scene_text(kFrames, 0.9)), s.scene);
    fs::rename(s.dir.write("box.new", "not a glb any more"), s.dir / "box.glb");
    const ChildResult r = child.wait();
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(contents(out), contents(reference));
    // The next run reads the new files, and refuses the broken glb by name.
    const ChildResult next = run_child(render_args(s, s.dir / "next"));
    EXPECT_EQ(next.exit_code, 2);
    EXPECT_THAT(next.err, HasSubstr("box.glb"));
}

}  // namespace
}  // namespace depthsim::testing
