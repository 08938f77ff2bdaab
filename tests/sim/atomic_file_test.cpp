#include "sim/atomic_file.h"

#include "sim/error.h"
#include "tests/support/error_message.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace depthsim::sim {
namespace {

namespace fs = std::filesystem;
using depthsim::testing::read_file;
using depthsim::testing::ScratchDir;
using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(AtomicFile, TemporaryIsHiddenBesideTargetAndKeepsExtension) {
    ScratchDir dir;
    const AtomicFile file(dir / "cam/000001.exr");
    const fs::path temp = file.temp_path();
    EXPECT_EQ(temp.parent_path(), dir / "cam");
    EXPECT_THAT(temp.filename().string(), StartsWith(".000001.exr.tmp-"));
    EXPECT_EQ(temp.extension(), ".exr");
    EXPECT_TRUE(fs::is_directory(dir / "cam"));  // parents are created
}

TEST(AtomicFile, TemporariesForOneTargetAreDistinct) {
    ScratchDir dir;
    const AtomicFile a(dir / "x.png");
    const AtomicFile b(dir / "x.png");
    EXPECT_NE(a.temp_path(), b.temp_path());
}

TEST(AtomicFile, CommitMovesBytesOntoTarget) {
    ScratchDir dir;
    const fs::path target = dir / "a/b/out.txt";
    AtomicFile file(target);
    file.write("hello");
    EXPECT_FALSE(fs::exists(target));  // nothing visible before commit
    EXPECT_EQ(read_file(file.temp_path()), "hello");
    file.commit();
    EXPECT_TRUE(file.committed());
    EXPECT_EQ(read_file(target), "hello");
    EXPECT_FALSE(fs::exists(file.temp_path()));
    EXPECT_EQ(dir.file_count(), 1);
}

TEST(AtomicFile, UncommittedTemporaryIsRemovedAndTargetKept) {
    ScratchDir dir;
    const fs::path target = dir.write("out.txt", "old");
    fs::path temp;
    {
        AtomicFile file(target);
        file.write("new, but abandoned");
        temp = file.temp_path();
        EXPECT_TRUE(fs::exists(temp));
    }
    EXPECT_FALSE(fs::exists(temp));
    EXPECT_EQ(read_file(target), "old");
    EXPECT_EQ(dir.file_count(), 1);
}

TEST(WriteFileAtomic, ReplacesExistingFile) {
    ScratchDir dir;
    const fs::path target = dir.write("out.txt", "old contents");
    write_file_atomic(target, "new");
    EXPECT_EQ(read_file(target), "new");
    EXPECT_EQ(dir.file_count(), 1);
}

TEST(WriteFileAtomic, ParentThatIsAFileThrowsNamingTargetAndLeavesNothing) {
    ScratchDir dir;
    dir.write("blocker", "a file, not a directory");
    const fs::path target = dir / "blocker/out.txt";
    const std::string message =
        testing::message_of<IoError>([&] { write_file_atomic(target, "x"); });
    EXPECT_THAT(message, StartsWith(target.string() + ": cannot write: cannot create directory"));
    EXPECT_EQ(dir.file_count(), 1);
    EXPECT_EQ(read_file(dir / "blocker"), "a file, not a directory");
}

TEST(WriteFileAtomic, TargetThatIsADirectoryThrowsAndLeavesNoTemporary) {
    ScratchDir dir;
    dir.write("target/inside.txt", "keep");
    const fs::path target = dir / "target";
    const std::string message =
        testing::message_of<IoError>([&] { write_file_atomic(target, "x"); });
    // The rename is what fails here, after the temporary was written.
    EXPECT_EQ(message, target.string() + ": cannot write: Is a directory");
    EXPECT_TRUE(fs::is_directory(target));
    EXPECT_EQ(dir.file_count(), 1);
}

TEST(ReadFileBytes, ReturnsExactBytes) {
    ScratchDir dir;
    const std::string bytes("a\0b\r\n\xff", 6);
    EXPECT_EQ(read_file_bytes(dir.write("f.bin", bytes)), bytes);
}

TEST(ReadFileBytes, MissingFileNamesPathFormatAndReason) {
    ScratchDir dir;
    const fs::path path = dir / "missing.pfm";
    EXPECT_EQ(testing::message_of<IoError>([&] { read_file_bytes(path, "PFM"); }),
              path.string() + ": cannot read PFM: No such file or directory");
}

TEST(ReadFileBytes, DirectoryIsAnError) {
    ScratchDir dir;
    EXPECT_EQ(testing::message_of<IoError>([&] { read_file_bytes(dir.path()); }),
              dir.path().string() + ": cannot read file: Is a directory");
}

}  // namespace
}  // namespace depthsim::sim
