// libFuzzer target: a glTF asset through the importer, as a .glb when it starts with the
// binary magic "glTF", else as a .gltf (JSON); then again playing its animation 0, with
// every moving instance and skinned prototype evaluated at a time inside and after a clip.
// Outcomes other than success or a clean sim::Error are findings (tests/fuzz/README.md).

#include "scenes/gltf_import.h"
#include "tests/fuzz/fuzz_support.h"

#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace depthsim;
    const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    const auto path = fuzz::write_input(glb ? "asset.glb" : "asset.gltf", data, size);
    fuzz::expect_clean([&] {
        sim::SceneDesc scene;
        scenes::import_gltf(path, sim::Affine3d::Identity(), "fuzz", scene);
    });
    fuzz::expect_clean([&] {
        scenes::GltfOptions options;
        options.animation.index = 0;
        sim::SceneDesc scene;
        scenes::import_gltf(path, options, "fuzz", scene);
        for (double t : {0.37, 1e3}) {
            for (const sim::Instance& instance : scene.instances) instance.world_from_object_at(t);
            for (const sim::Prototype& prototype : scene.prototypes) {
                if (prototype.skin) prototype.skin->posed(prototype, t);
            }
        }
    });
    return 0;
}
