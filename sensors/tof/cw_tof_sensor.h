#pragma once

#include "sensors/sensor.h"
#include "sim/params.h"

#include <memory>

namespace depthsim::sensors {

/// Builds a "tof_cw" sensor (sensors/tof/cw_tof_sensor.cpp) from its block.
std::unique_ptr<Sensor> make_cw_tof_sensor(const sim::Params& block);

}  // namespace depthsim::sensors
