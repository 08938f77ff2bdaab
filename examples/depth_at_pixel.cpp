// Using depthsim as a library: load a scene file, render its first sensor in
// memory, and print the exact ground truth at one pixel.
//
//   example_depth_at_pixel SCENE.json U V
//
// e.g. example_depth_at_pixel examples/minimal.json 159 119

#include "scenes/scene_file.h"
#include "sensors/registry.h"
#include "sim/error.h"
#include "sim/scene.h"

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

int main(int argc, char** argv) {
    using namespace depthsim;
    if (argc != 4) {
        std::fprintf(stderr, "usage: %s SCENE.json U V\n", argv[0]);
        return 2;
    }
    try {
        std::vector<std::unique_ptr<sensors::Sensor>> built;
        scenes::SceneFile file =
            scenes::load_scene_file(argv[1], [&](const sim::Params& block, std::size_t) {
                built.push_back(sensors::make_sensor(block));
            });
        const sim::Scene scene(std::move(file.world));
        sensors::FrameRequest request;
        request.seed = file.seed;
        const sim::Frame frame = built.front()->capture(scene, request).front().frame;

        const int u = std::atoi(argv[2]);
        const int v = std::atoi(argv[3]);
        if (u < 0 || v < 0 || u >= frame.width() || v >= frame.height()) {
            std::fprintf(stderr, "error: pixel (%d, %d) is outside the %d x %d image\n", u, v,
                         frame.width(), frame.height());
            return 2;
        }
        const std::size_t i = static_cast<std::size_t>(v) * frame.width() + u;
        std::printf("%s pixel (%d, %d):\n", built.front()->name().c_str(), u, v);
        std::printf("  Z       %.9g m\n", frame.floats("Z")[i]);
        std::printf("  range   %.9g m\n", frame.floats("range")[i]);
        std::printf("  P       (%.6g, %.6g, %.6g) m, camera frame\n", frame.floats("P.X")[i],
                    frame.floats("P.Y")[i], frame.floats("P.Z")[i]);
        std::printf("  N       (%.6g, %.6g, %.6g)\n", frame.floats("N.X")[i],
                    frame.floats("N.Y")[i], frame.floats("N.Z")[i]);
        const std::uint32_t instance = frame.uints("instance")[i];
        std::printf(
            "  instance %u (%s)\n", instance,
            instance == 0 ? "no surface" : scene.desc().instances[instance - 1].name.c_str());
        return 0;
    } catch (const sim::Error& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    }
}
