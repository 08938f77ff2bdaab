// libFuzzer target: a glTF asset through the importer, as a .glb when it starts with the
// binary magic "glTF", else as a .gltf (JSON).
// Outcomes other than success or a clean sim::Error are findings (tests/fuzz/README.md).

#include "scenes/gltf_import.h"
#include "tests/fuzz/fuzz_support.h"

#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    const auto path = depthsim::fuzz::write_input(glb ? "asset.glb" : "asset.gltf", data, size);
    depthsim::fuzz::expect_clean([&] {
        depthsim::sim::SceneDesc scene;
        depthsim::scenes::import_gltf(path, depthsim::sim::Affine3d::Identity(), "fuzz", scene);
    });
    return 0;
}
