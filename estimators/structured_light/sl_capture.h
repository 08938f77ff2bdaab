#pragma once
// The inputs of the structured-light estimator, read the way a real rig's output would be:
//
// A rendered frame: FRAME.exr with its sidecar FRAME.json (else the EXR header's
// depthsim/metadata), sensor_type "structured_light", channels pattern.<k> (float32 or
// uint32 DN, k = 0 .. K-1 in the order of the sidecar's /patterns/names); the ground
// truth channels proj.u, Z and mask.proj_shadow are kept for scoring when all three are
// present. The calibration keys are those of sl_calibration.h.
//
// A folder of captures: DIR/pattern_000.png, pattern_001.png, ... (pattern_<k:03d>.png,
// one per pattern of the stack, 8 or 16-bit grey or colour, colour averaged over R, G, B;
// values as stored, 0..255 or 0..65535 DN) plus a calibration file CALIB.json with the same
// keys as a sidecar. Every image must be the calibration's width x height.
//
// Errors: a missing channel or image, a wrong size, a bad calibration key throw
// sim::ConfigError (or sim::IoError for unreadable files) naming the file and what was
// expected.

#include "estimators/structured_light/sl_calibration.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace depthsim::estimators::structured_light {

/// Ground truth of a rendered frame (for scoring only; the estimator never reads it).
struct SlTruth {
    std::vector<float> proj_u;  ///< px, NaN where no surface / outside the projector
    std::vector<float> z_m;     ///< camera z-depth, +inf where no surface
    std::vector<float> shadow;  ///< mask.proj_shadow: 1 = not lit by the projector
};

struct SlInput {
    SlCalibration calibration;
    std::vector<std::vector<float>> planes;  ///< stack order, width * height DN each
    nlohmann::json metadata;                 ///< the sidecar or calibration file
    std::string source;                      ///< the EXR or folder, for messages
    std::optional<SlTruth> truth;

    /// The planes as spans, for estimate_structured_light().
    std::vector<std::span<const float>> plane_spans() const;
};

/// "pattern_<k:03d>.png".
std::string pattern_file_name(std::size_t k);

/// Reads a rendered structured-light frame (see above).
SlInput read_sl_frame(const std::filesystem::path& exr_path);

/// Reads a folder of captured PNGs and its calibration file (see above).
SlInput read_sl_folder(const std::filesystem::path& dir, const std::filesystem::path& calib_path);

}  // namespace depthsim::estimators::structured_light
