// libFuzzer target: an OpenEXR file through sim::read_exr (frames, estimator and score inputs).
// Outcomes other than success or a clean sim::Error are findings (tests/fuzz/README.md).

#include "sim/exr_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = depthsim::fuzz::write_input("frame.exr", data, size);
    depthsim::fuzz::expect_clean([&] { depthsim::sim::read_exr(path); });
    return 0;
}
