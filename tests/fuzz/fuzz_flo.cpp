// libFuzzer target: a Middlebury optical-flow file through sim::read_flo.
// Outcomes other than success or a clean sim::Error are findings (tests/fuzz/README.md).

#include "sim/flow_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = depthsim::fuzz::write_input("flow.flo", data, size);
    depthsim::fuzz::expect_clean([&] { depthsim::sim::read_flo(path); });
    return 0;
}
