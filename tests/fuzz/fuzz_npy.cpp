// libFuzzer target: a NumPy .npy file through scoring::read_npy.
// Outcomes other than success or a clean sim::Error are findings (tests/fuzz/README.md).

#include "estimators/scoring/npy_reader.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = depthsim::fuzz::write_input("map.npy", data, size);
    depthsim::fuzz::expect_clean([&] { depthsim::estimators::scoring::read_npy(path); });
    return 0;
}
