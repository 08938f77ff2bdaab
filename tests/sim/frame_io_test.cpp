// A frame's files (sim/frame_io.h): the EXR, the sidecar and the previews appear together,
// all or none, with no temporary left behind, and an error names the file the user sees.

#include "sim/frame_io.h"

#include "sim/error.h"
#include "sim/frame.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace depthsim::sim {
namespace {

namespace fs = std::filesystem;
using depthsim::testing::files_in;
using depthsim::testing::ScratchDir;
using ::testing::HasSubstr;
using ::testing::Not;

// A frame with every preview: colour, raw counts and depth.
Frame previewed_frame() {
    Frame frame(4, 3);
    for (const char* c : {"R", "G", "B"}) frame.add_float(c, "W/(m^2 sr)", "radiance", 0.5f);
    frame.add_float("Z", "m", "z-depth", 2.0f);
    frame.add_uint("raw", "DN", "raw counts");
    return frame;
}

std::vector<std::string> names(const std::vector<fs::path>& paths) {
    std::vector<std::string> out;
    for (const fs::path& p : paths) out.push_back(p.filename().string());
    return out;
}

TEST(FrameFiles, WritesTheExrTheSidecarAndEveryPreview) {
    ScratchDir dir;
    Frame frame = previewed_frame();
    const std::vector<fs::path> written = write_frame_files(frame, dir / "cam", 7);
    EXPECT_THAT(names(written),
                ::testing::ElementsAre("000007.exr", "000007.json", "000007_preview.png",
                                       "000007_raw_preview.png", "000007_depth_preview.png"));
    for (const fs::path& p : written) EXPECT_TRUE(fs::is_regular_file(p)) << p;
    EXPECT_EQ(files_in(dir / "cam").size(), written.size());  // no temporaries
}

TEST(FrameFiles, OneFileThatCannotBeWrittenLeavesNoneOfThem) {
    ScratchDir dir;
    // A directory where the depth preview goes: its rename fails after the others are done.
    fs::create_directories(dir / "cam/000007_depth_preview.png/inside");
    Frame frame = previewed_frame();
    try {
        write_frame_files(frame, dir / "cam", 7);
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        const std::string message = e.what();
        EXPECT_THAT(message, HasSubstr((dir / "cam/000007_depth_preview.png").string()));
        EXPECT_THAT(message, Not(HasSubstr(".tmp-")));
        EXPECT_EQ(message.find('\n'), std::string::npos);
    }
    // Only the directory that was in the way: no EXR, sidecar or preview, no temporary.
    std::vector<std::string> left;
    for (const fs::path& p : files_in(dir / "cam")) left.push_back(p.generic_string());
    EXPECT_THAT(left, ::testing::ElementsAre("000007_depth_preview.png",
                                             "000007_depth_preview.png/inside"));
}

}  // namespace
}  // namespace depthsim::sim
