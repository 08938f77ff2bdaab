#pragma once

#include "sensors/sensor.h"
#include "sim/params.h"

#include <memory>

namespace depthsim::sensors {

/// Builds a "stereo" rig (sensors/stereo/stereo_sensor.cpp) from its block.
std::unique_ptr<Sensor> make_stereo_sensor(const sim::Params& block);

}  // namespace depthsim::sensors
