#include "estimators/map_kind.h"

namespace depthsim::estimators {

std::string to_string(MapKind kind) {
    switch (kind) {
        case MapKind::kDepth:
            return "depth";
        case MapKind::kRange:
            return "range";
        case MapKind::kDisparity:
            return "disparity";
        case MapKind::kFlow:
            return "flow";
    }
    return "?";
}

std::optional<MapKind> parse_map_kind(std::string_view name) {
    for (MapKind k : {MapKind::kDepth, MapKind::kRange, MapKind::kDisparity, MapKind::kFlow}) {
        if (name == to_string(k)) return k;
    }
    return std::nullopt;
}

std::string unit_of(MapKind kind) {
    return kind == MapKind::kDepth || kind == MapKind::kRange ? "m" : "px";
}

}  // namespace depthsim::estimators
