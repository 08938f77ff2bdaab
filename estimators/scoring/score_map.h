#pragma once
// A depth, range or disparity map to score or to score against, read from any of the
// formats people exchange such maps in (Middlebury PFM, KITTI / Middlebury PNG, our EXR
// frames, NumPy .npy). Values are in the map's unit (m for depth and range, px for
// disparity), row-major, top row first.

#include "estimators/map_kind.h"
#include "sim/frame.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace depthsim::estimators::scoring {

// What a map holds, its name and unit: estimators/map_kind.h, shared with the estimators.
using estimators::MapKind;
using estimators::parse_map_kind;
using estimators::to_string;
using estimators::unit_of;

/// A map to score or to score against: row-major, top row first. In a prediction, a non-finite
/// value (NaN or ±inf) or, for PNG inputs, 0 is "no estimate" (invalid). In ground truth,
/// non-finite (+inf in PFM/EXR) or 0 in PNG is "unknown" (skipped).
struct ScoreMap {
    int width = 0;
    int height = 0;
    std::vector<float> values;
    std::string source;      // the spec it came from, for messages and the report
    nlohmann::json sidecar;  // our JSON sidecar / Middlebury calib as JSON, or null
    // Added by score-core:
    std::string channel;  // the EXR channel read ("" for other formats)
    /// The whole EXR frame when the map came from one (masks by channel name), else null.
    std::shared_ptr<const sim::Frame> frame;
};

/// A map spec split into its file and its optional EXR channel ("F.exr:range").
struct MapSpec {
    std::string file;
    std::string channel;  // empty: the default for the kind
};
/// Splits "F.exr:channel" (only EXR files take a channel; other specs are a file name).
MapSpec parse_map_spec(const std::string& spec);

/// The EXR channels tried, in order, for a map of `kind` when the spec names none:
/// depth -> "depth", "Z"; range -> "range"; disparity -> "disparity".
std::vector<std::string> default_channels(MapKind kind);

/// Reads "F.pfm", "F.exr" (default channel by kind: depth -> "depth" then "Z", range -> "range",
/// disparity -> "disparity") or "F.exr:channel", "F.png" (8/16-bit grey; value / scale), "F.npy"
/// (float32/float64, 2-D or HxWx1, little-endian, C order). Errors: sim::IoError / ConfigError with
/// one line naming the file and what was expected.
/// Every format's values are divided by `scale` (> 0). Integer samples (PNG, u1/u2 .npy) of 0
/// become +inf (unknown / no estimate, as Middlebury and KITTI store it). The sidecar is
/// F.json beside the file when it exists (for EXR, else the header's metadata).
ScoreMap read_score_map(const std::string& spec, MapKind kind, double scale);

}  // namespace depthsim::estimators::scoring
