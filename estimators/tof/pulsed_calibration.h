#pragma once
// The sidecar of a tof_pulsed frame as the pulsed-ToF estimators read it: the "tof"
// block (gated or direct), validated, in SI units. Keys per mode are listed in
// pulsed_calibration.cpp; other keys are ignored (a sidecar may carry more).

#include "sensors/tof/pulse_shape.h"
#include "sim/camera_model.h"
#include "sim/math.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::estimators::tof {

struct GateWindow {
    double start_s = 0.0;
    double width_s = 0.0;
    double end_s() const { return start_s + width_s; }
};

struct PulsedCalibration {
    enum class Mode { kGated, kDirect };
    Mode mode = Mode::kGated;
    sensors::PulseShape pulse = sensors::PulseShape::rectangular(1.0);
    // gated
    std::vector<GateWindow> gates;
    double background_width_s = 0.0;
    double black_level_dn = 0.0;
    double gain_dn_per_e = 1.0;
    double adc_max_dn = 4095.0;
    /// A gate at or above this DN is saturated: the ADC's top, or the full well's charge
    /// less 3 sigma of read noise when the pixel clips there first.
    double saturation_dn = 4095.0;
    // direct
    int bins = 0;
    double bin_width_s = 0.0;
    double histogram_start_s = 0.0;
    std::int64_t cycles = 0;
    int dead_bins = 0;  ///< bins dead after a detection (bins: one per cycle)
    double jitter_rms_s = 0.0;
    // both
    sim::Vec3d emitter_offset_m = sim::Vec3d::Zero();
    double speed_of_light_m_s = 299792458.0;
    /// The pixel rays, present only when the emitter is off the camera centre.
    std::optional<sim::CameraModel> camera;
};

/// Validates the sidecar `metadata` of a tof_pulsed frame (read from `file`, named in
/// errors). Throws sim::ConfigError ("f.json: /tof/bins: must be an integer in ...").
PulsedCalibration read_pulsed_calibration(const nlohmann::json& metadata, const std::string& file);

}  // namespace depthsim::estimators::tof
