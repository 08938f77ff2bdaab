// Calibration for converting score maps (see score_calibration.h).

#include "estimators/scoring/score_calibration.h"

#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/lens_params.h"
#include "sim/params.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <map>
#include <sstream>

namespace depthsim::estimators::scoring {

namespace fs = std::filesystem;

namespace {

constexpr float kInfF = std::numeric_limits<float>::infinity();

double calib_number(const std::map<std::string, std::string>& keys, const fs::path& path,
                    const std::string& key) {
    const auto it = keys.find(key);
    if (it == keys.end())
        throw sim::ConfigError(path.string(), key, "missing (expected KEY=VALUE)");
    std::istringstream in(it->second);
    double v = 0.0;
    if (!(in >> v) || !std::isfinite(v)) {
        throw sim::ConfigError(path.string(), key, "expected a number, got '" + it->second + "'");
    }
    return v;
}

// A count (width, height, ndisp): a whole number in [0, 2^24], so that it fits an int.
int calib_count(const std::map<std::string, std::string>& keys, const fs::path& path,
                const std::string& key) {
    const double v = calib_number(keys, path, key);
    if (!(v >= 0.0 && v <= double{1 << 24}) || v != std::floor(v)) {
        throw sim::ConfigError(path.string(), key,
                               fmt::format("expected a whole number in [0, 2^24], got {}", v));
    }
    return static_cast<int>(v);
}

// "[f 0 cx; 0 f cy; 0 0 1]" -> the 9 numbers.
std::vector<double> calib_matrix(const std::map<std::string, std::string>& keys,
                                 const fs::path& path, const std::string& key) {
    const auto it = keys.find(key);
    if (it == keys.end())
        throw sim::ConfigError(path.string(), key, "missing (expected KEY=[...])");
    std::string text = it->second;
    for (char& c : text) {
        if (c == '[' || c == ']' || c == ';' || c == ',') c = ' ';
    }
    std::istringstream in(text);
    std::vector<double> m;
    double v = 0.0;
    while (in >> v) m.push_back(v);
    if (m.size() != 9 || !(m[0] > 0.0) || !(m[4] > 0.0)) {
        throw sim::ConfigError(
            path.string(), key,
            "expected [f 0 cx; 0 f cy; 0 0 1] with f > 0, got '" + it->second + "'");
    }
    return m;
}

const nlohmann::json* find_block(const nlohmann::json& j, const char* key) {
    if (!j.is_object()) return nullptr;
    if (j.contains(key)) return &j[key];
    for (const char* nest : {"input"}) {
        if (!j.contains(nest) || !j[nest].is_object()) continue;
        const nlohmann::json& in = j[nest];
        if (in.contains("left") && in["left"].is_object() && in["left"].contains(key)) {
            return &in["left"][key];
        }
        if (in.contains(key)) return &in[key];
    }
    return nullptr;
}

// A sidecar block as Params, so a malformed value is reported with its key.
sim::Params params_of(const nlohmann::json& block, const std::string& source) {
    return sim::Params::root(block, source);
}

}  // namespace

ScoreCalibration read_middlebury_calib(const fs::path& path) {
    std::istringstream in(sim::read_file_bytes(path, "calib.txt"));
    std::map<std::string, std::string> keys;
    std::string line;
    while (std::getline(in, line)) {
        const std::size_t eq = line.find('=');
        if (eq == std::string::npos) continue;
        std::string key = line.substr(0, eq);
        while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
        keys[key] = line.substr(eq + 1);
    }
    ScoreCalibration c;
    c.source = path.string();
    const std::vector<double> k = calib_matrix(keys, path, "cam0");
    c.intrinsics = {k[0], k[4], k[2], k[5], k[1]};
    c.focal_px = k[0];
    c.doffs_px = calib_number(keys, path, "doffs");
    c.baseline_m = calib_number(keys, path, "baseline") / 1000.0;  // calib.txt: millimetres
    if (!(c.baseline_m > 0.0)) throw sim::ConfigError(path.string(), "baseline", "must be > 0");
    c.width = calib_count(keys, path, "width");
    c.height = calib_count(keys, path, "height");
    if (c.width < 1 || c.height < 1) {
        throw sim::ConfigError(path.string(), "width", "width and height must be >= 1");
    }
    if (keys.contains("ndisp")) c.ndisp = calib_count(keys, path, "ndisp");
    c.has_stereo = true;
    c.has_camera = true;
    return c;
}

std::optional<ScoreCalibration> calibration_from_sidecar(const nlohmann::json& sidecar,
                                                         const std::string& source, int width,
                                                         int height) {
    if (!sidecar.is_object()) return std::nullopt;
    ScoreCalibration c;
    c.source = source;
    c.width = sidecar.value("width", width);
    c.height = sidecar.value("height", height);
    if (const nlohmann::json* k = find_block(sidecar, "intrinsics"); k && k->is_object()) {
        c.intrinsics = sim::read_intrinsics(params_of(*k, source), c.width, c.height);
        if (const nlohmann::json* d = find_block(sidecar, "distortion"); d && d->is_object()) {
            c.distortion = sim::read_distortion(params_of(*d, source));
        }
        c.has_camera = true;
    }
    if (const nlohmann::json* rig = find_block(sidecar, "rig");
        rig && rig->is_object() && rig->contains("focal_length_px")) {
        const sim::Params p = params_of(*rig, source);
        c.focal_px = p.number("focal_length_px", sim::Range::positive());
        c.baseline_m = p.number("baseline_m", sim::Range::positive());
        c.doffs_px = 0.0;  // our disparity channel is f b / Z exactly
        c.has_stereo = true;
    }
    if (!c.has_camera && !c.has_stereo) return std::nullopt;
    return c;
}

ScoreCalibration read_calibration_file(const fs::path& path) {
    if (path.extension() == ".json") {
        const nlohmann::json j = sim::read_json_file(path.string());
        std::optional<ScoreCalibration> c = calibration_from_sidecar(j, path.string(), 0, 0);
        if (!c) {
            throw sim::ConfigError(path.string(), "",
                                   "expected intrinsics or rig.focal_length_px and rig.baseline_m");
        }
        return *c;
    }
    return read_middlebury_calib(path);
}

void convert_map(ScoreMap& map, MapKind from, MapKind to, const ScoreCalibration& calib,
                 const std::string& what) {
    if (from == to) return;
    const bool needs_stereo = from == MapKind::kDisparity || to == MapKind::kDisparity;
    const bool needs_camera = from == MapKind::kRange || to == MapKind::kRange;
    const std::string file = calib.source.empty() ? what : calib.source;
    const std::string task =
        calib.source.empty()
            ? fmt::format("converting {} to {} needs", to_string(from), to_string(to))
            : fmt::format("converting {} to {} ({}) needs", to_string(from), to_string(to), what);
    if (needs_stereo && !calib.has_stereo) {
        throw sim::ConfigError(file, "",
                               task +
                                   " a focal length and baseline (give --calib calib.txt or a "
                                   "sidecar with rig.focal_length_px and rig.baseline_m)");
    }
    if (needs_camera && !calib.has_camera) {
        throw sim::ConfigError(file, "",
                               task + " the camera intrinsics (give --calib with intrinsics)");
    }
    if (needs_camera && (calib.width != map.width || calib.height != map.height)) {
        throw sim::ConfigError(calib.source, "",
                               fmt::format("{} is {} x {}, but the calibration is for {} x {}",
                                           what, map.width, map.height, calib.width, calib.height));
    }
    std::vector<sim::Vec3d> rays;
    if (needs_camera) {
        rays = sim::CameraModel(map.width, map.height, calib.intrinsics, calib.distortion)
                   .pixel_rays();
    }
    const double fb = calib.focal_px * calib.baseline_m;
    for (std::size_t i = 0; i < map.values.size(); ++i) {
        double v = map.values[i];
        if (!std::isfinite(v)) continue;  // unknown / invalid stays as it is
        // To depth first.
        if (from == MapKind::kDisparity)
            v = v + calib.doffs_px > 0.0 ? fb / (v + calib.doffs_px) : kInfF;
        if (from == MapKind::kRange) v = v * rays[i].z();
        // Then to the target.
        if (to == MapKind::kDisparity) v = v > 0.0 ? fb / v - calib.doffs_px : std::nan("");
        if (to == MapKind::kRange) v = rays[i].z() > 0.0 ? v / rays[i].z() : std::nan("");
        map.values[i] = static_cast<float>(v);
    }
}

}  // namespace depthsim::estimators::scoring
