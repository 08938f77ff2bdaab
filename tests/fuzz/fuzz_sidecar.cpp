// libFuzzer target: a JSON sidecar as score and estimate read one back: parsed by
// sim::read_json_file, then given to every reader of sidecar metadata (score's calibration,
// the ToF and structured-light calibrations, the sensor type).
// Outcomes other than success or a clean sim::Error are findings (tests/fuzz/README.md).

#include "estimators/scoring/score_calibration.h"
#include "estimators/structured_light/sl_calibration.h"
#include "estimators/tof/tof_frame.h"
#include "sim/params.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace ds = depthsim;
    const auto path = ds::fuzz::write_input("frame.json", data, size);
    const std::string name = path.string();
    nlohmann::json sidecar;
    ds::fuzz::expect_clean([&] { sidecar = ds::sim::read_json_file(name); });
    if (sidecar.is_discarded() || sidecar.is_null()) return 0;
    ds::fuzz::expect_clean([&] { ds::estimators::scoring::read_calibration_file(path); });
    ds::fuzz::expect_clean(
        [&] { ds::estimators::scoring::calibration_from_sidecar(sidecar, name, 64, 48); });
    ds::fuzz::expect_clean([&] { ds::estimators::tof::read_tof_calibration(sidecar, name); });
    ds::fuzz::expect_clean(
        [&] { ds::estimators::structured_light::read_sl_calibration(sidecar, name); });
    ds::fuzz::expect_clean([&] { ds::sim::Params::root(sidecar, name).string("sensor_type"); });
    return 0;
}
