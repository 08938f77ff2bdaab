// Reading score maps from PFM, EXR, PNG and .npy (see score_map.h).

#include "estimators/scoring/score_map.h"

#include "estimators/scoring/npy_reader.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/grey_image.h"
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

std::string lower(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return text;
}

// Whether channel `name` holds a map of `kind` as other tools name it: its last '.'-separated
// component, ignoring case, is the kind's name ("Depth", "cam.depth", "left.disp"), or for
// depth "z" alone or after a "depth" layer ("z", "depth.Z", "ViewLayer.Depth.Z"). A bare
// "*.Z" is not enough: positions and normals ("P.Z", "ViewLayer.Normal.Z") end in Z too.
bool loose_match(const std::string& name, MapKind kind) {
    std::vector<std::string> parts;  // the '.'-separated components, lower case
    std::string rest = lower(name);
    for (std::size_t dot; (dot = rest.find('.')) != std::string::npos; rest.erase(0, dot + 1)) {
        parts.push_back(rest.substr(0, dot));
    }
    parts.push_back(rest);
    const std::string& last = parts.back();
    const std::string layer = parts.size() >= 2 ? parts[parts.size() - 2] : std::string();
    switch (kind) {
        case MapKind::kDepth:
            return last == "depth" || (last == "z" && (parts.size() == 1 || layer == "depth"));
        case MapKind::kDisparity:
            return last == "disparity" || last == "disp";
        case MapKind::kRange:
            return last == "range";
        case MapKind::kFlow:
            return last == "flow";
    }
    return false;
}

std::vector<std::string> channel_names(const sim::Frame& frame) {
    std::vector<std::string> names;
    for (const sim::Channel& c : frame.channels()) names.push_back(c.name);
    return names;
}

// A frame whose only channels are R, G, B (and A), as grey when R = G = B and A = 1 (else a
// ConfigError naming the first pixel); nullopt for any other set of channels.
std::optional<std::vector<float>> grey_rgb_values(const sim::Frame& frame,
                                                  const std::string& file) {
    std::vector<std::string> names = channel_names(frame);
    std::sort(names.begin(), names.end());
    const bool rgb = names == std::vector<std::string>{"B", "G", "R"};
    const bool rgba = names == std::vector<std::string>{"A", "B", "G", "R"};
    if (!rgb && !rgba) return std::nullopt;
    sim::ImageF image;
    image.width = frame.width();
    image.height = frame.height();
    image.channels = rgba ? 4 : 3;
    image.bits = 32;
    image.is_float = true;
    const std::size_t n = frame.pixel_count();
    image.pixels.resize(n * image.channels);
    const char* order[] = {"R", "G", "B", "A"};
    for (int c = 0; c < image.channels; ++c) {
        const std::vector<float> v = channel_values(*frame.find(order[c]));
        for (std::size_t i = 0; i < n; ++i) image.pixels[i * image.channels + c] = v[i];
    }
    return sim::grey_from_image(std::move(image), file).pixels;
}

[[noreturn]] void no_channel(const sim::Frame& frame, const MapSpec& spec, MapKind kind) {
    const std::vector<std::string> tried = default_channels(kind);
    const std::string wanted =
        spec.channel.empty() ? fmt::format("{} (the default for {}; name one as FILE.exr:CHANNEL)",
                                           fmt::join(tried, " or "), to_string(kind))
                             : spec.channel;
    throw sim::ConfigError(spec.file, "",
                           fmt::format("no channel {}; the file has: {}", wanted,
                                       fmt::join(channel_names(frame), ", ")));
}

ScoreMap read_exr_map(const MapSpec& spec, MapKind kind) {
    auto frame = std::make_shared<const sim::Frame>(sim::read_exr(spec.file));
    ScoreMap map;
    const sim::Channel* found = spec.channel.empty() ? find_map_channel(*frame, kind, spec.file)
                                                     : frame->find(spec.channel);
    if (found != nullptr) {
        map.values = channel_values(*found);
        map.channel = found->name;
    } else if (auto grey =
                   spec.channel.empty() ? grey_rgb_values(*frame, spec.file) : std::nullopt) {
        map.values = std::move(*grey);
        map.channel = frame->find("R")->name;  // the grey samples are R's
    } else {
        no_channel(*frame, spec, kind);
    }
    map.width = frame->width();
    map.height = frame->height();
    map.sidecar = sidecar_beside(spec.file);
    if (map.sidecar.is_null() && !frame->metadata().empty()) map.sidecar = frame->metadata();
    map.frame = std::move(frame);
    return map;
}

ScoreMap read_png_map(const fs::path& path, std::optional<double> scale) {
    sim::ImageF image = sim::grey_from_image(sim::read_image(path), path.string());
    ScoreMap map;
    map.width = image.width;
    map.height = image.height;
    map.values = std::move(image.pixels);
    map.scale = scale.value_or(!image.is_float && image.bits == 16 ? kPng16DefaultScale : 1.0);
    apply_scale(map.values, map.scale, !image.is_float);
    return map;
}

}  // namespace

MapSpec parse_map_spec(const std::string& spec) {
    std::error_code ec;
    if (fs::exists(spec, ec)) return {spec, ""};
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

const sim::Channel* find_map_channel(const sim::Frame& frame, MapKind kind,
                                     const std::string& file) {
    for (const std::string& name : default_channels(kind)) {
        if (const sim::Channel* c = frame.find(name)) return c;
    }
    std::vector<const sim::Channel*> candidates;
    for (const sim::Channel& c : frame.channels()) {
        if (loose_match(c.name, kind)) candidates.push_back(&c);
    }
    if (candidates.size() > 1) {
        std::vector<std::string> names;
        for (const sim::Channel* c : candidates) names.push_back(c->name);
        throw sim::ConfigError(
            file, "",
            fmt::format("several channels could hold the {}: {}; name one as FILE.exr:CHANNEL",
                        to_string(kind), fmt::join(names, ", ")));
    }
    if (candidates.size() == 1) return candidates.front();
    if (frame.channels().size() == 1) {
        const std::string only = lower(frame.channels()[0].name);
        if (only == "y" || only == "r") return &frame.channels()[0];
    }
    return nullptr;
}

ScoreMap read_score_map(const std::string& spec, MapKind kind, std::optional<double> scale) {
    const MapSpec parsed = parse_map_spec(spec);
    DS_CHECK(!scale || (*scale > 0.0 && std::isfinite(*scale)), "scale {}", scale.value_or(0.0));
    const std::string ext = lower_extension(parsed.file);
    ScoreMap map;
    if (ext == ".exr") {
        map = read_exr_map(parsed, kind);
        map.scale = scale.value_or(1.0);
        apply_scale(map.values, map.scale, false);
    } else if (ext == ".pfm") {
        sim::ImageF image = sim::grey_from_image(sim::read_pfm(parsed.file), parsed.file);
        map.width = image.width;
        map.height = image.height;
        map.values = std::move(image.pixels);
        map.scale = scale.value_or(1.0);
        apply_scale(map.values, map.scale, false);
        map.sidecar = sidecar_beside(parsed.file);
    } else if (ext == ".png") {
        map = read_png_map(parsed.file, scale);
        map.sidecar = sidecar_beside(parsed.file);
    } else if (ext == ".npy") {
        NpyArray array = read_npy(parsed.file);
        map.width = array.width;
        map.height = array.height;
        map.values = std::move(array.values);
        map.scale = scale.value_or(1.0);
        apply_scale(map.values, map.scale, array.integer);
        map.sidecar = sidecar_beside(parsed.file);
    } else {
        throw sim::ConfigError(parsed.file, "",
                               "expected a .pfm, .exr[:channel], .png or .npy file");
    }
    map.source = spec;
    return map;
}

}  // namespace depthsim::estimators::scoring
