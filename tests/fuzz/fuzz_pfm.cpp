// libFuzzer target: a portable float map through sim::read_pfm (Middlebury disparity).
// Outcomes other than success or a clean sim::Error are findings (tests/fuzz/README.md).

#include "sim/pfm_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = depthsim::fuzz::write_input("disp.pfm", data, size);
    depthsim::fuzz::expect_clean([&] { depthsim::sim::read_pfm(path); });
    return 0;
}
