#include "sensors/camera/camera_params.h"

#include "sim/lens_params.h"
#include "sim/pose.h"

#include <cctype>
#include <cmath>

namespace depthsim::sensors {

using sim::Range;

std::string read_sensor_name(const sim::Params& block) {
    const std::string name = block.string("name");
    bool ok = !name.empty() && name.front() != '.' && name.size() <= 128;
    for (char c : name) {
        const bool allowed =
            std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
        ok = ok && allowed;
    }
    if (!ok) {
        block.fail_value("name",
                         "must be 1-128 letters, digits, '_', '-' or '.', not starting with '.'");
    }
    return name;
}

CameraConfig read_camera_config(const sim::Params& block) {
    CameraConfig config;
    config.name = read_sensor_name(block);
    constexpr std::int64_t kMaxSide = 32768;
    config.width = static_cast<int>(block.integer("width", 1, kMaxSide));
    config.height = static_cast<int>(block.integer("height", 1, kMaxSide));
    config.intrinsics =
        sim::read_intrinsics(block.object("intrinsics"), config.width, config.height);
    if (const auto d = block.optional_object("distortion")) {
        config.distortion = sim::read_distortion(*d);
    } else {
        block.record("distortion", sim::distortion_json(config.distortion));
    }
    config.world_from_camera = sim::read_pose(block.object("pose"));
    return config;
}

sim::CameraModel camera_model(const CameraConfig& camera) {
    return sim::CameraModel(camera.width, camera.height, camera.intrinsics, camera.distortion);
}

}  // namespace depthsim::sensors
