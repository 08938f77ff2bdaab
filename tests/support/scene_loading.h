#pragma once
// Scene files from JSON text for the sensor tests, loaded as the CLI loads them: the
// world through the scene loader, every sensor block through the sensor registry.

#include "scenes/scene_file.h"
#include "sensors/registry.h"
#include "sensors/sensor.h"
#include "sim/scene.h"
#include "tests/support/test_support.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace depthsim::testing {

/// A loaded scene file: the world, its sensors in file order, and its seed.
struct LoadedScene {
    std::unique_ptr<sim::Scene> scene;
    std::vector<std::unique_ptr<sensors::Sensor>> sensors;
    std::uint64_t seed = 0;
};

/// Loads the scene file `json` (no assets) from a scratch folder; throws as the loader does.
inline LoadedScene load_scene(const std::string& json) {
    const ScratchDir dir;
    LoadedScene out;
    scenes::SceneFile file = scenes::load_scene_file(
        dir.write("scene.json", json), [&](const sim::Params& block, std::size_t) {
            out.sensors.push_back(sensors::make_sensor(block));
        });
    out.scene = std::make_unique<sim::Scene>(std::move(file.world));
    out.seed = file.seed;
    return out;
}

}  // namespace depthsim::testing
