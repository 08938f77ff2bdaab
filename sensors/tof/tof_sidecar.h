#pragma once
// The sidecar of a ToF sensor's frame (tof_cw, tof_pulsed): the camera's keys
// (sensors/camera/camera_block.h) with the ToF units, the "tof" block an estimator
// reads, the ADC range and preview channel of a DN readout, and the resolved block.

#include "sensors/camera/camera_params.h"
#include "sensors/camera/lens.h"
#include "sensors/pixel/pixel_model.h"
#include "sensors/pixel/sensor_array.h"
#include "sensors/sensor.h"
#include "sim/math.h"

#include <nlohmann/json.hpp>

namespace depthsim::sensors {

/// What a ToF sidecar says beyond the camera's geometry.
struct TofSidecar {
    const char* sensor_type = "";            ///< "tof_cw", "tof_pulsed"
    nlohmann::json tof;                      ///< the "tof" block (what an estimator needs)
    const PixelModel* dn_readout = nullptr;  ///< the pixel model of a DN readout; none: counts
    const char* preview_raw_channel = "";    ///< the raw channel previews show (DN readouts)
};

/// Writes a ToF sidecar: the camera keys at `world_from_camera` (raw in DN with a DN
/// readout, else in counts), "tof", adc_max_dn and preview_raw_channel of a DN readout,
/// and "sensor", the resolved block.
void describe_tof_sensor(const TofSidecar& sidecar, const CameraConfig& camera,
                         const sim::Affine3d& world_from_camera, const Lens& lens,
                         const SensorArray& array, const nlohmann::json& resolved,
                         const FrameRequest& request, nlohmann::json& meta);

}  // namespace depthsim::sensors
