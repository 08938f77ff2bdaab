// libFuzzer target: a PNG through sim::read_image (OpenImageIO; disparity PNGs, captured
// patterns, stereo views, masks).
// Outcomes other than success or a clean sim::Error are findings (tests/fuzz/README.md).

#include "sim/png_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = depthsim::fuzz::write_input("image.png", data, size);
    depthsim::fuzz::expect_clean([&] { depthsim::sim::read_image(path); });
    return 0;
}
