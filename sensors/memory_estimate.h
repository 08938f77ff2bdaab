#pragma once
// What one capture of a sensor will allocate, estimated from its configuration before
// anything is rendered, so that `depthsim render` refuses a scene that would exhaust the
// machine (sim/memory_limit.h) with the estimate in the message.
//
// The bytes per pixel of each part are measured: the growth of the peak resident size of
// `depthsim render` between a sensor at 1x and at 4x its example's resolution, with the
// configuration varied one term at a time (tests/sensors/memory_estimate_test.cpp checks
// each sensor against a measurement). They cover the sensor's working buffers (doubles),
// its frame channels (floats) and the EXR encoded in memory before it is written.

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace depthsim::sensors {

struct MemoryEstimate {
    struct Part {
        std::string what;
        std::uint64_t bytes = 0;
    };
    std::vector<Part> parts;

    /// Adds `bytes_per_pixel` x `pixels` bytes for `what` ("ground truth", "transient of 200
    /// bins").
    void add(std::string what, std::uint64_t pixels, double bytes_per_pixel) {
        parts.push_back({std::move(what),
                         static_cast<std::uint64_t>(std::ceil(bytes_per_pixel * double(pixels)))});
    }
    /// Appends every part of `other`, each named with `prefix` ("left view: ").
    void add(const MemoryEstimate& other, const std::string& prefix = "") {
        for (const Part& p : other.parts) parts.push_back({prefix + p.what, p.bytes});
    }
    std::uint64_t total() const {
        std::uint64_t sum = 0;
        for (const Part& p : parts) sum += p.bytes;
        return sum;
    }
};

/// "image 1.2 GiB, ground truth 2.0 GiB".
std::string describe(const MemoryEstimate& estimate);

}  // namespace depthsim::sensors
