#pragma once
// The scene-file block of a continuous-wave ToF camera ("type": "tof_cw"); the
// parameter table is in cw_tof_config.cpp.

#include "sensors/camera/camera_params.h"
#include "sensors/camera/lens.h"
#include "sensors/pixel/pixel_model.h"
#include "sensors/pixel/sensor_array.h"
#include "sensors/tof/correlation.h"
#include "sensors/tof/tof_emitter.h"
#include "sensors/tof/transient.h"
#include "sim/params.h"
#include "sim/pose.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <vector>

namespace depthsim::sensors {

/// One exposure of the pixel: the correlation samples of one frequency it captures
/// at once, and when it starts relative to the frame time.
struct SubFrame {
    std::size_t frequency = 0;
    std::vector<std::size_t> samples;  // indices into CwTofConfig::tap_phase_rad
    double start_s = 0.0;
};

struct CwTofConfig {
    CameraConfig camera;
    sim::Motion motion;
    Lens lens;
    SensorArray array;
    PixelModelParams pixel;
    TofEmitter emitter;
    std::vector<double> modulation_hz;
    std::vector<double> exposure_s;     // per frequency
    int taps = 4;                       // storage nodes per pixel
    std::vector<double> tap_phase_rad;  // correlation samples per frequency
    Correlation correlation = Correlation::sine();
    double modulation_contrast = 0.8;
    bool sequential = false;  // one sample per exposure instead of `taps` at once
    double readout_s = 0.0;
    double idle_s = 0.0;
    TransientSettings render;
    double tap_gain_mismatch = 0.0;      // std of a sample's gain (fraction)
    double tap_offset_mismatch_e = 0.0;  // std of a sample's offset (e-)
    double phase_offset_rad = 0.0;       // std of a pixel's phase offset
    int transient_bins = 0;              // 0: no transient export
    double transient_bin_width_m = 0.0;
    bool ground_truth = true;

    /// The exposures of one frame, in order, with their start times.
    std::vector<SubFrame> subframes() const;
    /// The "tof" block of the sidecar (what an estimator needs).
    nlohmann::json tof_json(const PixelModel& pixel_model) const;
};

/// Reads a "tof_cw" sensor block. Throws ConfigError.
CwTofConfig read_cw_tof_config(const sim::Params& block);

}  // namespace depthsim::sensors
