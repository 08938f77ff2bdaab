#include "sensors/tof/tof_sidecar.h"

#include "sensors/camera/camera_block.h"

namespace depthsim::sensors {

void describe_tof_sensor(const TofSidecar& sidecar, const CameraConfig& camera,
                         const sim::Affine3d& world_from_camera, const Lens& lens,
                         const SensorArray& array, const nlohmann::json& resolved,
                         const FrameRequest& request, nlohmann::json& meta) {
    describe_camera_geometry(sidecar.sensor_type, camera, world_from_camera, lens, array, request,
                             meta);
    const char* raw_unit = sidecar.dn_readout != nullptr ? "DN" : "counts";
    meta["units"] = {{"length", "m"}, {"time", "s"}, {"raw", raw_unit}, {"charge", "e-"}};
    meta["tof"] = sidecar.tof;
    if (sidecar.dn_readout != nullptr) {
        meta["adc_max_dn"] = sidecar.dn_readout->max_dn();
        meta["preview_raw_channel"] = sidecar.preview_raw_channel;
    }
    meta["sensor"] = resolved;
}

}  // namespace depthsim::sensors
