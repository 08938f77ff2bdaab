#include "sensors/memory_estimate.h"

#include "sim/memory_limit.h"

namespace depthsim::sensors {

std::string describe(const MemoryEstimate& estimate) {
    std::string out;
    for (const MemoryEstimate::Part& p : estimate.parts) {
        if (!out.empty()) out += ", ";
        out += p.what + " " + sim::format_bytes(p.bytes);
    }
    return out;
}

}  // namespace depthsim::sensors
