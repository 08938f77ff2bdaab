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
    double scale = 1.0;      // what the stored values were divided by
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
/// Splits "F.exr:channel" (only EXR files take a channel; other specs are a file name). A spec
/// that names an existing file as a whole is that file, even when it contains ':'.
MapSpec parse_map_spec(const std::string& spec);

/// The EXR channels tried first, in order, for a map of `kind` when the spec names none:
/// depth -> "depth", "Z"; range -> "range"; disparity -> "disparity".
std::vector<std::string> default_channels(MapKind kind);

/// The channel of `frame` (read from `file`) that holds a map of `kind` when the spec names
/// none: the first of default_channels(kind) the frame has; else the one channel whose last
/// '.'-separated component, ignoring case, is the kind's name ("Depth", "cam.depth"; disparity
/// also "disp"), or for depth "z" alone or after a "depth" layer ("depth.Z",
/// "ViewLayer.Depth.Z"; not "P.Z" or "Normal.Z"); else the frame's only channel when it is "Y"
/// or "R" in any case (grey files from image tools). Returns null when there is none; throws
/// ConfigError listing the candidates when several match.
const sim::Channel* find_map_channel(const sim::Frame& frame, MapKind kind,
                                     const std::string& file);

/// The scale a map stored as 16-bit integer PNG is divided by when none is given: 256,
/// KITTI's convention for disparity and depth (value / 256, 0 = unknown).
constexpr double kPng16DefaultScale = 256.0;

/// Reads "F.pfm" (Pf, or PF with R = G = B), "F.exr" (channel by find_map_channel; an EXR
/// whose only channels are R, G, B[, A] with R = G = B and A = 1 is read as grey) or
/// "F.exr:channel", "F.png" (8/16-bit grey, or grey stored as RGB / with opaque alpha;
/// sim/grey_image.h), "F.npy" (npy_reader.h). Errors: sim::IoError / ConfigError with one line
/// naming the file and what was expected.
/// Every format's values are divided by `scale` (> 0); without one, a 16-bit PNG by
/// kPng16DefaultScale and everything else by 1. Integer samples (PNG, integer .npy) of 0 become
/// +inf (unknown / no estimate, as Middlebury and KITTI store it). The sidecar is F.json beside
/// the file when it exists (for EXR, else the header's metadata).
ScoreMap read_score_map(const std::string& spec, MapKind kind,
                        std::optional<double> scale = std::nullopt);

}  // namespace depthsim::estimators::scoring
