#pragma once
// The calibration of a camera-projector pair as the structured-light decoder reads it:
// from a frame's sidecar (written by the structured_light sensor) or from a calibration
// file beside a folder of captured images. Both use the same keys:
//
//   width, height        integers             camera image size, px
//   intrinsics           object               camera K (sim/lens_params.h keys)
//   distortion           object, optional     camera Brown-Conrady coefficients
//   projector            object               {width, height, intrinsics, distortion
//                                              (optional), camera_from_projector: 4x4
//                                              row-major rigid, maps projector-frame points
//                                              to camera-frame points; other keys ignored}
//   patterns             array or object      the pattern stack
//                                              (sensors/structured_light/patterns.h)
//   sensor/pixel         object, optional     {gain_dn_per_e, read_noise_e, black_level_dn}
//                                              for the noise-relative thresholds
//   adc_max_dn           number, optional     largest DN (recorded, not required)
//
// Other keys are ignored: a sidecar holds more than the decoder needs. Every check throws
// sim::ConfigError naming the file and the JSON path.

#include "sensors/structured_light/patterns.h"
#include "sim/camera_model.h"
#include "sim/math.h"

#include <nlohmann/json.hpp>

#include <string>

namespace depthsim::estimators::structured_light {

/// Temporal noise of a DN value: var = K (DN - black) + (K read_noise_e)^2 + 1/12.
struct PixelNoise {
    double gain_dn_per_e = 0.0;   ///< K; 0 = no shot noise known
    double read_noise_e = 0.0;    ///< e- rms
    double black_level_dn = 0.0;  ///< DN at zero signal

    /// Variance (DN^2) of one sample of value `dn`.
    double variance_dn2(double dn) const {
        const double signal = dn > black_level_dn ? dn - black_level_dn : 0.0;
        const double read_dn = gain_dn_per_e * read_noise_e;
        return gain_dn_per_e * signal + read_dn * read_dn + 1.0 / 12.0;
    }
};

struct SlCalibration {
    sim::CameraModel camera{1, 1, {}, {}};
    sim::CameraModel projector{1, 1, {}, {}};
    /// Maps projector-frame points to camera-frame points (OpenCV frames), m.
    sim::Affine3d camera_from_projector = sim::Affine3d::Identity();
    sensors::PatternStack patterns;
    PixelNoise noise;
};

/// Reads the calibration keys above from `document` (read from `file`); throws
/// sim::ConfigError naming the JSON path.
SlCalibration read_sl_calibration(const nlohmann::json& document, const std::string& file);

}  // namespace depthsim::estimators::structured_light
