#pragma once
// What a map holds (sim/conventions.h): z-depth along the optical axis (m), range from the
// camera centre (m), rectified disparity (px, x_right = x_left - d) or optical flow (px).

#include <optional>
#include <string>
#include <string_view>

namespace depthsim::estimators {

enum class MapKind { kDepth, kRange, kDisparity, kFlow };

/// "depth", "range", "disparity", "flow".
std::string to_string(MapKind kind);
/// The kind named `name` ("depth", "range", "disparity", "flow"), or nullopt.
std::optional<MapKind> parse_map_kind(std::string_view name);
/// The unit of a map of `kind`: "m" or "px".
std::string unit_of(MapKind kind);

}  // namespace depthsim::estimators
