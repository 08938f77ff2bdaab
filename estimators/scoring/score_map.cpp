// Reading score maps from PFM, EXR, PNG and .npy (see score_map.h).

#include "estimators/scoring/score_map.h"

#include "estimators/scoring/npy_reader.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/params.h"
#include "sim/pfm_io.h"
#include "sim/png_io.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>

namespace depthsim::estimators::scoring {

namespace fs = std::filesystem;

namespace {

constexpr float kUnknown = std::numeric_limits<float>::infinity();

std::string lower_extension(const fs::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

nlohmann::json sidecar_beside(const fs::path& file) {
    fs::path json = file;
    json.replace_extension(".json");
    if (json == file || !fs::exists(json)) return nullptr;
    return sim::read_json_file(json.string());
}

// Integer samples of 0 are unknown (Middlebury v2 / KITTI PNGs), the others value / scale.
void apply_scale(std::vector<float>& values, double scale, bool integer) {
    for (float& v : values) {
        if (integer && v == 0.0f) {
            v = kUnknown;
        } else {
            v = static_cast<float>(v / scale);
        }
    }
}

std::vector<float> channel_values(const sim::Channel& c) {
    if (c.type() == sim::ChannelType::kFloat32) return std::get<std::vector<float>>(c.data);
    const auto& u = std::get<std::vector<std::uint32_t>>(c.data);
    return std::vector<float>(u.begin(), u.end());
}

ScoreMap read_exr_map(const MapSpec& spec, MapKind kind) {
    auto frame = std::make_shared<const sim::Frame>(sim::read_exr(spec.file));
    std::vector<std::string> tried =
        spec.channel.empty() ? default_channels(kind) : std::vector<std::string>{spec.channel};
    const sim::Channel* found = nullptr;
    for (const std::string& name : tried) {
        if ((found = frame->find(name)) != nullptr) break;
    }
    if (found == nullptr) {
        std::vector<std::string> names;
        for (const sim::Channel& c : frame->channels()) names.push_back(c.name);
        const std::string wanted =
            spec.channel.empty()
                ? fmt::format("{} (the default for {}; name one as FILE.exr:CHANNEL)",
                              fmt::join(tried, " or "), to_string(kind))
                : spec.channel;
        throw sim::ConfigError(
            spec.file, "",
            fmt::format("no channel {}; the file has: {}", wanted, fmt::join(names, ", ")));
    }
    ScoreMap map;
    map.width = frame->width();
    map.height = frame->height();
    map.values = channel_values(*found);
    map.channel = found->name;
    map.sidecar = sidecar_beside(spec.file);
    if (map.sidecar.is_null() && !frame->metadata().empty()) map.sidecar = frame->metadata();
    map.frame = std::move(frame);
    return map;
}

ScoreMap read_png_map(const fs::path& path, double scale) {
    sim::ImageF image = sim::read_image(path);
    if (image.channels != 1) {
        throw sim::ConfigError(
            path.string(), "",
            fmt::format("expected a grey (1-channel) image, got {} channels", image.channels));
    }
    ScoreMap map;
    map.width = image.width;
    map.height = image.height;
    map.values = std::move(image.pixels);
    apply_scale(map.values, scale, image.bits <= 16);
    return map;
}

}  // namespace

MapSpec parse_map_spec(const std::string& spec) {
    const std::size_t colon = spec.rfind(':');
    if (colon != std::string::npos) {
        const std::string file = spec.substr(0, colon);
        if (lower_extension(file) == ".exr") return {file, spec.substr(colon + 1)};
    }
    return {spec, ""};
}

std::vector<std::string> default_channels(MapKind kind) {
    switch (kind) {
        case MapKind::kDepth:
            return {"depth", "Z"};
        case MapKind::kRange:
            return {"range"};
        case MapKind::kDisparity:
            return {"disparity"};
        case MapKind::kFlow:
            return {"flow"};
    }
    return {};
}

ScoreMap read_score_map(const std::string& spec, MapKind kind, double scale) {
    const MapSpec parsed = parse_map_spec(spec);
    DS_CHECK(scale > 0.0 && std::isfinite(scale), "scale {}", scale);
    const std::string ext = lower_extension(parsed.file);
    ScoreMap map;
    if (ext == ".exr") {
        map = read_exr_map(parsed, kind);
        apply_scale(map.values, scale, false);
    } else if (ext == ".pfm") {
        sim::ImageF image = sim::read_pfm(parsed.file);
        if (image.channels != 1) {
            throw sim::ConfigError(parsed.file, "",
                                   "expected a 1-channel PFM ('Pf'), got a 3-channel 'PF'");
        }
        map.width = image.width;
        map.height = image.height;
        map.values = std::move(image.pixels);
        apply_scale(map.values, scale, false);
        map.sidecar = sidecar_beside(parsed.file);
    } else if (ext == ".png") {
        map = read_png_map(parsed.file, scale);
        map.sidecar = sidecar_beside(parsed.file);
    } else if (ext == ".npy") {
        NpyArray array = read_npy(parsed.file);
        map.width = array.width;
        map.height = array.height;
        map.values = std::move(array.values);
        apply_scale(map.values, scale, array.integer);
        map.sidecar = sidecar_beside(parsed.file);
    } else {
        throw sim::ConfigError(parsed.file, "",
                               "expected a .pfm, .exr[:channel], .png or .npy file");
    }
    map.source = spec;
    return map;
}

}  // namespace depthsim::estimators::scoring
