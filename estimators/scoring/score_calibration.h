#pragma once
// The calibration that turns one kind of map into another for scoring: a rectified pair's
// focal length, baseline and doffs (disparity <-> depth) and a camera's intrinsics and
// distortion (depth <-> range), read from our JSON sidecars or a Middlebury calib.txt.
//
//   disparity -> depth:  Z = baseline * f / (d + doffs)    (Middlebury 2014's calib.txt;
//                        our sidecars' disparity is f b / Z exactly, so doffs = 0 for them)
//   depth -> range:      r = Z / ray_z, ray = the unit camera ray through the pixel centre

#include "estimators/scoring/score_map.h"
#include "sim/camera_model.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>

namespace depthsim::estimators::scoring {

struct ScoreCalibration {
    std::string source;  // the file it came from, for messages
    bool has_stereo = false;
    double focal_px = 0.0;
    double baseline_m = 0.0;
    double doffs_px = 0.0;  // x-difference of the principal points (cx1 - cx0)
    int ndisp = 0;          // calib.txt's disparity range (0: unknown)
    bool has_camera = false;
    int width = 0;
    int height = 0;
    sim::Intrinsics intrinsics;
    sim::Distortion distortion;
};

/// Reads a Middlebury 2014 calib.txt: cam0=[f 0 cx; 0 f cy; 0 0 1], doffs, baseline (mm),
/// width, height, ndisp (other keys are ignored). Throws IoError if unreadable and
/// ConfigError "FILE: KEY: expected ..." for a missing or malformed key.
ScoreCalibration read_middlebury_calib(const std::filesystem::path& path);

/// The calibration in one of our sidecars (a frame's or an estimate's, whose input.left /
/// input holds the frame's): "intrinsics" (+ "distortion", "width", "height") and a
/// rectified rig's rig.focal_length_px and rig.baseline_m. Nullopt when it has neither.
/// `width` x `height` is the map's size, used when the sidecar has none.
std::optional<ScoreCalibration> calibration_from_sidecar(const nlohmann::json& sidecar,
                                                         const std::string& source, int width,
                                                         int height);

/// Reads --calib FILE: a Middlebury calib.txt, or a JSON sidecar of ours (.json).
ScoreCalibration read_calibration_file(const std::filesystem::path& path);

/// Converts `map` in place from `from` to `to` with `calib`. Unknown / invalid values stay
/// non-finite; disparity d with d + doffs <= 0 becomes +inf depth (at infinity). Throws
/// ConfigError naming `what` (e.g. "--pred p.pfm") when the calibration lacks what the
/// conversion needs or its size differs from the map's.
void convert_map(ScoreMap& map, MapKind from, MapKind to, const ScoreCalibration& calib,
                 const std::string& what);

}  // namespace depthsim::estimators::scoring
