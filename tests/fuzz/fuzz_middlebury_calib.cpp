// libFuzzer target: a Middlebury 2014 calib.txt through scoring::read_middlebury_calib.
// Outcomes other than success or a clean sim::Error are findings (tests/fuzz/README.md).

#include "estimators/scoring/score_calibration.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = depthsim::fuzz::write_input("calib.txt", data, size);
    depthsim::fuzz::expect_clean(
        [&] { depthsim::estimators::scoring::read_middlebury_calib(path); });
    return 0;
}
