// Reading stereo views from EXR frames and images (see stereo_input.h).

#include "estimators/stereo/stereo_input.h"

#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/params.h"
#include "sim/png_io.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace depthsim::estimators::stereo {

namespace fs = std::filesystem;

namespace {

bool is_exr(const fs::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    return ext == ".exr";
}

StereoView read_image_view(const fs::path& path) {
    const sim::ImageF image = sim::read_image(path);
    StereoView view;
    view.path = path.string();
    view.format = "image";
    view.image.width = image.width;
    view.image.height = image.height;
    const bool integer = image.bits == 8 || image.bits == 16;
    const double scale = integer ? 255.0 / ((1 << image.bits) - 1) : 1.0;
    view.needs_scale = !integer;
    const int nc = image.channels;
    view.image.pixels.resize(static_cast<std::size_t>(image.width) * image.height);
    for (std::size_t i = 0; i < view.image.pixels.size(); ++i) {
        const float* p = image.pixels.data() + i * nc;
        const double v = nc >= 3 ? 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2] : p[0];
        view.image.pixels[i] = static_cast<float>(v * scale);
    }
    return view;
}

nlohmann::json read_sidecar(const fs::path& path, const sim::Frame& frame, std::string& name) {
    fs::path sidecar = path;
    sidecar.replace_extension(".json");
    std::error_code ec;
    if (fs::exists(sidecar, ec)) {
        name = sidecar.string();
        try {
            const std::string text = sim::read_file_bytes(sidecar, "JSON");
            sim::check_json_depth(text, name);
            return nlohmann::json::parse(text);
        } catch (const nlohmann::json::exception& e) {
            throw sim::ConfigError(name, "", fmt::format("not valid JSON ({})", e.what()));
        }
    }
    name = path.string() + " (header depthsim/metadata)";
    return frame.metadata();
}

std::optional<std::vector<float>> float_channel(const sim::Frame& frame, const std::string& name,
                                                const std::string& file) {
    const sim::Channel* c = frame.find(name);
    if (c == nullptr) return std::nullopt;
    if (c->type() != sim::ChannelType::kFloat32) {
        throw sim::ConfigError(file, "",
                               fmt::format("channel {}: must be float32, got uint32", name));
    }
    const auto v = frame.floats(name);
    return std::vector<float>(v.begin(), v.end());
}

StereoView read_exr_view(const fs::path& path, const std::string& channel) {
    const sim::Frame frame = sim::read_exr(path);
    StereoView view;
    view.path = path.string();
    view.format = "exr";
    view.channel = channel.empty() ? "raw" : channel;
    std::string meta_name;
    view.metadata = read_sidecar(path, frame, meta_name);
    const sim::Channel* c = frame.find(view.channel);
    if (c == nullptr) {
        std::string names;
        for (const sim::Channel& ch : frame.channels())
            names += (names.empty() ? "" : ", ") + ch.name;
        throw sim::ConfigError(view.path, "",
                               fmt::format("has no channel \"{}\" (channels: {}; choose one with "
                                           "--channel)",
                                           view.channel, names));
    }
    view.image.width = frame.width();
    view.image.height = frame.height();
    view.image.pixels.resize(frame.pixel_count());
    if (c->type() == sim::ChannelType::kUint32) {
        const nlohmann::json* max =
            view.metadata.is_object() && view.metadata.contains("adc_max_dn")
                ? &view.metadata["adc_max_dn"]
                : nullptr;
        if (max == nullptr || !max->is_number() || !(max->get<double>() > 0.0)) {
            throw sim::ConfigError(
                meta_name, "/adc_max_dn",
                fmt::format("must be a number > 0 to normalise the uint32 "
                            "channel {}, got {}",
                            view.channel, max == nullptr ? "nothing" : max->dump()));
        }
        const double scale = 255.0 / max->get<double>();
        const auto dn = frame.uints(view.channel);
        for (std::size_t i = 0; i < dn.size(); ++i)
            view.image.pixels[i] = static_cast<float>(dn[i] * scale);
    } else {
        const auto v = frame.floats(view.channel);
        std::copy(v.begin(), v.end(), view.image.pixels.begin());
        view.needs_scale = true;
    }
    view.truth_disparity = float_channel(frame, "disparity", view.path);
    view.truth_nonocc = float_channel(frame, "mask.nonocc", view.path);
    return view;
}

}  // namespace

StereoView read_stereo_view(const fs::path& path, const std::string& channel) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
        throw sim::IoError(fmt::format("{}: cannot read image: no such file", path.string()));
    }
    if (is_exr(path)) return read_exr_view(path, channel);
    if (!channel.empty()) {
        throw sim::UsageError(fmt::format(
            "--channel {}: applies to EXR frames only, {} is an image", channel, path.string()));
    }
    return read_image_view(path);
}

void scale_to_grey(StereoView& left, StereoView& right) {
    float max = 0.0f;
    for (StereoView* v : {&left, &right}) {
        if (!v->needs_scale) continue;
        for (float& p : v->image.pixels) {
            if (!std::isfinite(p)) p = 0.0f;
            max = std::max(max, p);
        }
    }
    const float scale = max > 0.0f ? 255.0f / max : 1.0f;
    for (StereoView* v : {&left, &right}) {
        if (!v->needs_scale) continue;
        for (float& p : v->image.pixels) p *= scale;
        v->needs_scale = false;
    }
}

}  // namespace depthsim::estimators::stereo
