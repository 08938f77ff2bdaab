#pragma once
// The scene-file block of a pulsed time-of-flight camera ("type": "tof_pulsed"),
// gated (indirect) or direct (SPAD + TDC histogram); the parameter table is in
// pulsed_tof_config.cpp.

#include "sensors/camera/camera_params.h"
#include "sensors/camera/lens.h"
#include "sensors/pixel/pixel_model.h"
#include "sensors/pixel/sensor_array.h"
#include "sensors/tof/pulse_shape.h"
#include "sensors/tof/tof_emitter.h"
#include "sensors/tof/transient.h"
#include "sim/params.h"
#include "sim/pose.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <vector>

namespace depthsim::sensors {

/// One integration window of a gated pixel, relative to the laser trigger.
struct Gate {
    double start_s = 0.0;
    double width_s = 0.0;
    double end_s() const { return start_s + width_s; }
};

/// The SPAD and its time-to-digital converter (mode "direct").
struct SpadParams {
    int bins = 0;
    double bin_width_s = 0.0;
    std::int64_t cycles = 0;          // laser pulses per frame
    double cycle_s = 0.0;             // laser repetition period
    double jitter_rms_s = 0.0;        // Gaussian timing jitter (SPAD + TDC + laser), std
    double pde = 0.0;                 // photon detection efficiency at the emitter's wavelength
    double dark_count_rate_hz = 0.0;  // primary dark counts per second
    double dead_time_s = 0.0;
    bool noise = true;  // false: expected counts

    /// Dead time in whole bins after the detection bin (rounded up); `bins` when the
    /// detector can fire at most once per cycle (dead time >= cycle_s).
    int dead_bins() const;
};

struct PulsedTofConfig {
    enum class Mode { kGated, kDirect };

    CameraConfig camera;
    sim::Motion motion;  // from camera.world_from_camera at t = 0; frames at their time's pose
    Lens lens;
    SensorArray array;
    PixelModelParams pixel;  // gated only
    TofEmitter emitter;      // power_w is the peak power of a pulse
    Mode mode = Mode::kGated;
    PulseShape pulse = PulseShape::rectangular(30e-9);
    std::int64_t repetitions = 0;      // gated: pulses per frame, each gate integrating over all
    double repetition_period_s = 0.0;  // gated: from one pulse to the next
    std::vector<Gate> gates;           // gated
    Gate background;                   // gated: the window integrated with the emitter off
    SpadParams spad;                   // direct
    TransientSettings render;
    bool ground_truth = true;

    /// The laser's pulse period: repetition_period_s (gated) or cycle_s (direct).
    double pulse_period_s() const {
        return mode == Mode::kGated ? repetition_period_s : spad.cycle_s;
    }
    /// How long a frame's pulse train lasts: pulses x period, from the frame's time.
    double exposure_s() const {
        return pulse_period_s() *
               static_cast<double>(mode == Mode::kGated ? repetitions : spad.cycles);
    }
    /// The "tof" block of the sidecar (what an estimator needs). `pixel_model` is
    /// used in gated mode only (ADC range).
    nlohmann::json tof_json(const PixelModel* pixel_model) const;
};

/// Reads a "tof_pulsed" sensor block. Throws ConfigError.
PulsedTofConfig read_pulsed_tof_config(const sim::Params& block);

}  // namespace depthsim::sensors
