// libFuzzer target: the generic map reader of `depthsim score` (scoring::read_score_map).
// The first byte chooses the file's extension (byte % 4: .pfm, .exr, .png, .npy) and the map
// kind ((byte / 4) % 3: depth, range, disparity); the rest is the file.
// Outcomes other than success or a clean sim::Error are findings (tests/fuzz/README.md).

#include "estimators/scoring/score_map.h"
#include "tests/fuzz/fuzz_support.h"

#include <array>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using depthsim::estimators::scoring::MapKind;
    if (size == 0) return 0;
    constexpr std::array<const char*, 4> kNames = {"map.pfm", "map.exr", "map.png", "map.npy"};
    constexpr std::array<MapKind, 3> kKinds = {MapKind::kDepth, MapKind::kRange,
                                               MapKind::kDisparity};
    const auto path = depthsim::fuzz::write_input(kNames[data[0] % 4], data + 1, size - 1);
    depthsim::fuzz::expect_clean([&] {
        depthsim::estimators::scoring::read_score_map(path.string(), kKinds[(data[0] / 4) % 3],
                                                      1.0);
    });
    return 0;
}
