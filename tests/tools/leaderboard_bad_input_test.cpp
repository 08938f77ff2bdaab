// `depthsim leaderboard` on bad input: an unknown suite, an unknown estimator, malformed
// --external specs and folders, unreadable or wrongly sized prediction files, a bad suite
// manifest. Each gives one line naming the culprit, exit status 2, and writes nothing
// (every check runs before anything is rendered).

#include "sim/pfm_io.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

class LeaderboardBadInput : public ::testing::Test {
  protected:
    std::string smoke(const std::string& more) const {
        return "leaderboard --suite smoke --out " + quoted(dir / "out") + " " + more;
    }
    // An external folder with one PFM of w x h for `scene`.
    fs::path external(const std::string& name, const std::string& scene, int w, int h) const {
        const fs::path folder = dir / name / scene;
        fs::create_directories(folder);
        sim::write_pfm(folder / "000000.pfm", w, h, 1,
                       std::vector<float>(static_cast<std::size_t>(w) * h, 1.0f));
        return dir / name;
    }
    ScratchDir dir;
};

TEST_F(LeaderboardBadInput, UnknownSuiteNamesTheBuiltInOnes) {
    expect_bad_input("leaderboard --suite nosuch --out " + quoted(dir / "out"),
                     "--suite nosuch: unknown suite, expected one of: smoke, v1", dir.path());
    expect_bad_input(
        "leaderboard --suite " + quoted(dir / "missing.json") + " --out " + quoted(dir / "out"),
        "missing.json: no such suite file", dir.path());
}

TEST_F(LeaderboardBadInput, UnknownEstimatorListsTheSuitesRows) {
    expect_bad_input(smoke("--estimators sgm,nosuch"),
                     "--estimators sgm,nosuch: unknown estimator \"nosuch\", expected a "
                     "comma-separated list of: bm, asw, sgm, plane_sweep, structured_light, "
                     "tof_cw, tof_pulsed",
                     dir.path());
}

// Each test runs the CLI a few times only: a run costs about a second (process start)
// even when it stops at the first check.
TEST_F(LeaderboardBadInput, MalformedExternalSpecs) {
    expect_bad_input(smoke("--external nodir"), "--external nodir: expected NAME=DIR", dir.path());
    expect_bad_input(smoke("--external 'a b=x'"), "expected NAME=DIR", dir.path());
    expect_bad_input(smoke("--external x=" + quoted(dir / "absent")), "absent: no such folder",
                     dir.path());
}

TEST_F(LeaderboardBadInput, ExternalNamesMustBeNewRows) {
    const fs::path good = external("good", "stereo_textured", 64, 48);
    expect_bad_input(smoke("--external sgm=" + quoted(good)), "the name sgm is already a row",
                     dir.path());
    expect_bad_input(smoke("--external a=" + quoted(good) + " --external a=" + quoted(good)),
                     "the name a is already a row", dir.path());
}

TEST_F(LeaderboardBadInput, ExternalFolderHoldsOnlySceneFolders) {
    const fs::path unknown_scene = external("unknown_scene", "no_such_scene", 64, 48);
    expect_bad_input(smoke("--external u=" + quoted(unknown_scene)),
                     "no_such_scene: expected only folders named after the scenes of suite "
                     "smoke: stereo_textured, sl_box_shadow, tof_cw_corner, tof_gated_corner",
                     dir.path());
    const fs::path badly_named = external("badly_named", "sl_box_shadow", 128, 96);
    dir.write("badly_named/sl_box_shadow/frame0.pfm", "");
    expect_bad_input(smoke("--external n=" + quoted(badly_named)),
                     "frame0.pfm: expected prediction files named <frame:06d>.pfm, .exr or .npy",
                     dir.path());
}

TEST_F(LeaderboardBadInput, ExternalFramesAreUniqueAndInRange) {
    const fs::path twice = external("twice", "sl_box_shadow", 128, 96);
    fs::copy_file(twice / "sl_box_shadow/000000.pfm", twice / "sl_box_shadow/000000.npy");
    expect_bad_input(smoke("--external t=" + quoted(twice)), "a second file for frame 0",
                     dir.path());
    const fs::path late = external("late", "sl_box_shadow", 128, 96);
    fs::rename(late / "sl_box_shadow/000000.pfm", late / "sl_box_shadow/000003.pfm");
    expect_bad_input(smoke("--external l=" + quoted(late)),
                     "frame 3 is outside scene sl_box_shadow's frames 0..0", dir.path());
}

TEST_F(LeaderboardBadInput, BadPredictionFiles) {
    const fs::path small = external("small", "tof_cw_corner", 8, 6);
    expect_bad_input(smoke("--external s=" + quoted(small)),
                     "000000.pfm: is 8 x 6, the frames of scene tof_cw_corner are 32 x 24",
                     dir.path());
    const fs::path garbage = external("garbage", "tof_cw_corner", 32, 24);
    dir.write("garbage/tof_cw_corner/000000.pfm", "Pf\n32 24\n-1\nshort");
    expect_bad_input(smoke("--external g=" + quoted(garbage)), "garbage/tof_cw_corner/000000.pfm",
                     dir.path());
}

class LeaderboardBadManifest : public LeaderboardBadInput {
  protected:
    // A suite of one scene entry (the smoke suite's CW-ToF scene, sensor "tof") with
    // `rest` as its remaining keys; returns the command that runs it.
    std::string run_entry(const std::string& sensor, const std::string& rest) const {
        const std::string file =
            source_path("scenes/builtin/suites/smoke/tof_cw_corner.json").string();
        const fs::path m = dir.write(
            "suite.json", R"({"name": "mine", "version": 1, "scenes": [{"name": "s", "file": ")" +
                              file + R"(", "sensor": ")" + sensor + "\", " + rest + "}]}");
        return "leaderboard --suite " + quoted(m) + " --out " + quoted(dir / "out");
    }
};

TEST_F(LeaderboardBadManifest, EstimatorMustFitTheSensorAndKind) {
    expect_bad_input(run_entry("tof", R"("kind": "range", "main_mask": "all", "masks": [],
        "estimators": [{"id": "sgm", "type": "stereo", "options": {"method": "sgm", "max_disp": 8}}])"),
                     "suite.json: /scenes/0/estimators/0/type: needs a stereo sensor, and sensor "
                     "\"tof\" is tof_cw",
                     dir.path());
    expect_bad_input(run_entry("tof", R"("kind": "depth", "main_mask": "all", "masks": [],
        "estimators": [{"id": "cw", "type": "tof_cw", "options": {}}])"),
                     "/scenes/0/estimators/0/type: cannot be scored as depth", dir.path());
}

TEST_F(LeaderboardBadManifest, KeysAreChecked) {
    expect_bad_input(run_entry("tof", R"("kind": "range", "main_mask": "mpi", "masks": [],
        "estimators": [])"),
                     "/scenes/0/main_mask: must be \"all\" or one of the scene's masks",
                     dir.path());
    expect_bad_input(run_entry("tof", R"("kind": "range", "main_mask": "all", "masks": [],
        "estimators": [{"id": "cw", "type": "tof_cw", "options": {"min_amplitude": 3}}])"),
                     "/scenes/0/estimators/0/options/min_amplitude: unknown key", dir.path());
    expect_bad_input(run_entry("cam", R"("kind": "range", "main_mask": "all", "masks": [],
        "estimators": [])"),
                     "/scenes/0/sensor: must name a sensor of", dir.path());
}

TEST_F(LeaderboardBadInput, EverySceneOfSuiteV1LoadsBeforeTheExternalsAreChecked) {
    // The external folder is checked after every scene file of v1 has been loaded and
    // validated (with its sensors), so reaching its message proves v1 is well formed.
    expect_bad_input("leaderboard --suite v1 --out " + quoted(dir / "out") +
                         " --external x=" + quoted(dir / "absent"),
                     "--external x=", dir.path());
}

}  // namespace
}  // namespace depthsim::testing
