#include "sensors/registry.h"

#include "sensors/camera/camera_sensor.h"
#include "sensors/stereo/stereo_sensor.h"
#include "sensors/structured_light/structured_light_sensor.h"
#include "sensors/tof/cw_tof_sensor.h"
#include "sensors/tof/pulsed_tof_sensor.h"

#include <array>
#include <string_view>

namespace depthsim::sensors {

namespace {

using Factory = std::unique_ptr<Sensor> (*)(const sim::Params& block);

struct Entry {
    std::string_view type;
    Factory make;
};

// One line per sensor family.
constexpr std::array kSensorTypes = {
    Entry{"camera", &make_camera_sensor},
    Entry{"stereo", &make_stereo_sensor},
    Entry{"tof_cw", &make_cw_tof_sensor},
    Entry{"tof_pulsed", &make_pulsed_tof_sensor},
    Entry{"structured_light", &make_structured_light_sensor},
};

}  // namespace

std::vector<std::string> sensor_types() {
    std::vector<std::string> out;
    for (const Entry& e : kSensorTypes) out.emplace_back(e.type);
    return out;
}

std::unique_ptr<Sensor> make_sensor(const sim::Params& block) {
    const std::string type = block.string("type");
    // Every sensor's clock, read before the type's factory refuses keys it did not read.
    const SensorClock clock = read_sensor_clock(block);
    for (const Entry& e : kSensorTypes) {
        if (e.type != type) continue;
        std::unique_ptr<Sensor> sensor = e.make(block);
        sensor->set_clock(clock);
        return sensor;
    }
    std::string listed;
    for (const Entry& e : kSensorTypes) {
        listed += (listed.empty() ? "\"" : ", \"") + std::string(e.type) + "\"";
    }
    block.fail_value("type", "unknown sensor type, expected one of " + listed);
}

}  // namespace depthsim::sensors
