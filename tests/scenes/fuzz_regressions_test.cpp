// Inputs the fuzz targets found (tests/fuzz/regressions/) for the scene file and the glTF
// importer: each is refused with a clean error, and the specific bugs are checked by name.

#include "tests/support/fuzz_regressions.h"

#include "scenes/asset_error.h"
#include "scenes/gltf_import.h"
#include "scenes/scene_file.h"
#include "sensors/registry.h"
#include "sim/error.h"
#include "sim/scene_desc.h"
#include "tests/support/error_message.h"
#include "tests/support/scoped_memory_limit.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

namespace depthsim::scenes {
namespace {

using depthsim::testing::expect_clean_outcome;
using depthsim::testing::fuzz_regression;
using depthsim::testing::fuzz_regressions;
using depthsim::testing::message_of;
using depthsim::testing::ScratchDir;
using ::testing::EndsWith;
using ::testing::HasSubstr;

SceneFile load(const std::filesystem::path& path) {
    return load_scene_file(
        path, [](const sim::Params& block, std::size_t) { sensors::make_sensor(block); });
}

std::string import_message(const std::filesystem::path& path) {
    sim::SceneDesc scene;
    return message_of<AssetError>(
        [&] { import_gltf(path, sim::Affine3d::Identity(), "fuzz", scene); });
}

TEST(FuzzRegressions, EverySceneFileAndGltfInputIsRefusedCleanly) {
    for (const auto& input : fuzz_regressions("scene_file")) {
        expect_clean_outcome(input, [&] { load(input); });
    }
    for (const auto& input : fuzz_regressions("gltf")) {
        expect_clean_outcome(input, [&] {
            sim::SceneDesc scene;
            import_gltf(input, sim::Affine3d::Identity(), "fuzz", scene);
        });
    }
}

// 100000 nested arrays in a scene file overflowed the stack; they are refused before parsing.
TEST(FuzzRegressions, DeeplyNestedSceneFileIsAConfigError) {
    const ScratchDir dir;
    const auto path = dir.write(
        "scene.json", "{\"objects\": " + std::string(100000, '[') + std::string(100000, ']') + "}");
    EXPECT_THAT(message_of<sim::ConfigError>([&] { load(path); }),
                HasSubstr("arrays and objects nest deeper than 128 levels at line 1"));
}

// fuzz_gltf: an accessor of count 1e9 allocated 24 GB before its bufferView was checked; now
// the bufferView is checked first, and an accessor without one is bounded.
TEST(FuzzRegressions, GltfAccessorCountIsCheckedBeforeAllocating) {
    EXPECT_THAT(import_message(fuzz_regression("gltf", "count_1e9.gltf")),
                EndsWith("1000000000 elements of 12 bytes (stride 12) from byteOffset 0 run past "
                         "the end of bufferView 0 (36 bytes)"));
    EXPECT_THAT(import_message(fuzz_regression("gltf", "count_1e9_no_view.gltf")),
                EndsWith("count 1000000000 without a bufferView needs 22 GiB, above the memory "
                         "limit of 16 GiB (raise it with --memory-limit)"));
}

// fuzz_gltf: a buffer URI starting with a NUL names the glTF's own folder, which tinygltf's
// file check accepted and its reader then sized at 2^63 bytes (ASan allocation-size-too-big);
// only regular files are read now, within the memory limit.
TEST(FuzzRegressions, GltfBufferUriNamingAFolderIsNotRead) {
    EXPECT_THAT(import_message(fuzz_regression("gltf", "buffer_uri_names_its_folder.gltf")),
                HasSubstr("File not found"));
    // A buffer file above the memory limit is refused with its size, before it is read.
    const ScratchDir dir;
    dir.write("big.bin", std::string(4096, '\0'));
    const auto gltf =
        dir.write("big.gltf", R"({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 4096,
                        "uri": "big.bin"}]})");
    const testing::ScopedMemoryLimit limit(1024);
    EXPECT_THAT(import_message(gltf),
                HasSubstr("the file has 4.0 KiB, more than depthsim reads (1.0 KiB)"));
}

}  // namespace
}  // namespace depthsim::scenes
