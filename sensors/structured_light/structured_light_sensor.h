#pragma once

#include "sensors/sensor.h"
#include "sim/params.h"

#include <memory>

namespace depthsim::sensors {

/// Builds a "structured_light" sensor (sensors/structured_light/structured_light_sensor.cpp)
/// from its block. Throws ConfigError naming the JSON path.
std::unique_ptr<Sensor> make_structured_light_sensor(const sim::Params& block);

}  // namespace depthsim::sensors
