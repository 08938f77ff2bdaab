#pragma once
// "type": "tof_pulsed" — a pulsed time-of-flight camera, gated or direct (SPAD);
// model and channels in pulsed_tof_sensor.cpp, parameters in pulsed_tof_config.cpp.

#include "sensors/sensor.h"
#include "sim/params.h"

#include <memory>

namespace depthsim::sensors {

/// Builds a pulsed ToF camera from its scene-file block. Throws ConfigError.
std::unique_ptr<Sensor> make_pulsed_tof_sensor(const sim::Params& block);

}  // namespace depthsim::sensors
