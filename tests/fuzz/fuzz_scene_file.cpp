// libFuzzer target: a scene file (JSON text) through the scene loader and validator, every sensor block
// through the sensor registry, as `depthsim render` loads it (nothing is rendered).
// Outcomes other than success or a clean sim::Error are findings (tests/fuzz/README.md).

#include "scenes/scene_file.h"
#include "sensors/registry.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = depthsim::fuzz::write_input("scene.json", data, size);
    depthsim::fuzz::expect_clean([&] {
        depthsim::scenes::load_scene_file(path,
                                          [](const depthsim::sim::Params& block, std::size_t) {
                                              depthsim::sensors::make_sensor(block);
                                          });
    });
    return 0;
}
