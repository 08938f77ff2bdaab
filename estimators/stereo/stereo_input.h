#pragma once
// Reading one view of a stereo pair from a file a real rig could have written:
//
//   *.exr   a depthsim camera frame (sensor_type "stereo" or "camera"): channel `raw`
//           (uint32 DN, divided by the sidecar's `adc_max_dn` and scaled to 0 .. 255) or
//           the one given (a uint32 channel likewise; a float channel, e.g. `R` or `NIR`,
//           is scaled with the other view by scale_to_grey()). The sidecar is FRAME.json
//           beside it, else the EXR header's depthsim/metadata. The ground-truth channels
//           `disparity` (px) and `mask.nonocc` are kept for scoring when present.
//   other   any image OpenImageIO reads (PNG 8 or 16 bit, grey, grey + alpha, RGB, RGBA):
//           samples divided by 2^bits - 1 and scaled to 0 .. 255; colour becomes Rec. 709
//           luma 0.2126 R + 0.7152 G + 0.0722 B of the stored (gamma-encoded) values;
//           alpha is ignored. Float images are scaled like float channels.
//
// Errors: an unreadable file throws sim::IoError naming it; a missing channel, a sidecar
// without a valid adc_max_dn, or a ground-truth channel of the wrong type throws
// sim::ConfigError naming the file and what was expected.

#include "estimators/stereo/cost_volume.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::estimators::stereo {

/// One view as read.
struct StereoView {
    GreyImage image;
    std::string path;     ///< as given, for messages and the sidecar
    std::string format;   ///< "exr" or "image"
    std::string channel;  ///< the EXR channel used ("" for images)
    /// True when the values are not yet on the grey scale (float data): see scale_to_grey().
    bool needs_scale = false;
    nlohmann::json metadata;                            ///< the EXR sidecar (null for images)
    std::optional<std::vector<float>> truth_disparity;  ///< EXR `disparity`, px
    std::optional<std::vector<float>> truth_nonocc;     ///< EXR `mask.nonocc`, 0/1
};

/// Reads `path`; `channel` selects the EXR channel (empty: `raw`) and must be empty for
/// other files (sim::UsageError otherwise).
StereoView read_stereo_view(const std::filesystem::path& path, const std::string& channel);

/// Scales the float data of both views (those with needs_scale) by one factor so that the
/// larger finite maximum of the two becomes 255; non-finite samples become 0.
void scale_to_grey(StereoView& left, StereoView& right);

}  // namespace depthsim::estimators::stereo
