#pragma once
// The last step of every sensor factory (make_*_sensor): the block's "type", which
// make_sensor() has dispatched on, is marked read, any key no reader took is refused,
// the memory a frame will need is checked against the limit (before the sensor's own
// per-pixel tables exist), and the sensor is built with the resolved block that its
// sidecar records.

#include "sensors/sensor.h"
#include "sim/memory_limit.h"
#include "sim/params.h"

#include <memory>
#include <utility>

namespace depthsim::sensors {

/// Builds `S(args..., block.resolved())` once every key of `block` has been read and
/// `S::estimate_memory(args...)` is within the memory limit (sim/memory_limit.h). Throws
/// ConfigError naming a key that no reader took, or giving the estimate.
template <typename S, typename... Args>
std::unique_ptr<Sensor> build_sensor(const sim::Params& block, Args&&... args) {
    block.string("type");
    block.finish();
    const MemoryEstimate estimate = S::estimate_memory(std::as_const(args)...);
    sim::check_memory_estimate(estimate.total(), "one frame: " + describe(estimate), block.file(),
                               block.path());
    return std::make_unique<S>(std::forward<Args>(args)..., block.resolved());
}

}  // namespace depthsim::sensors
