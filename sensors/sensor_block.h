#pragma once
// The last step of every sensor factory (make_*_sensor): the block's "type", which
// make_sensor() has dispatched on, is marked read, any key no reader took is refused,
// and the sensor is built with the resolved block that its sidecar records.

#include "sensors/sensor.h"
#include "sim/params.h"

#include <memory>
#include <utility>

namespace depthsim::sensors {

/// Builds `S(args..., block.resolved())` once every key of `block` has been read.
/// Throws ConfigError naming a key that no reader took.
template <typename S, typename... Args>
std::unique_ptr<Sensor> build_sensor(const sim::Params& block, Args&&... args) {
    block.string("type");
    block.finish();
    return std::make_unique<S>(std::forward<Args>(args)..., block.resolved());
}

}  // namespace depthsim::sensors
