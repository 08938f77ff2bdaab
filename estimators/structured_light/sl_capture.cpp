#include "estimators/structured_light/sl_capture.h"

#include "estimators/tof/tof_frame.h"
#include "sim/error.h"
#include "sim/params.h"
#include "sim/png_io.h"

#include <fmt/format.h>

namespace depthsim::estimators::structured_light {

namespace fs = std::filesystem;

namespace {

std::vector<float> channel_values(const sim::Channel& c) {
    if (c.type() == sim::ChannelType::kFloat32) return std::get<std::vector<float>>(c.data);
    const auto& u = std::get<std::vector<std::uint32_t>>(c.data);
    return std::vector<float>(u.begin(), u.end());
}

std::optional<std::vector<float>> float_channel(const sim::Frame& frame, const char* name) {
    const sim::Channel* c = frame.find(name);
    if (c == nullptr || c->type() != sim::ChannelType::kFloat32) return std::nullopt;
    return std::get<std::vector<float>>(c->data);
}

// Grey DN values of an image as stored: the first channel of grey(+alpha), the mean of
// R, G, B of colour.
std::vector<float> grey_values(const sim::ImageF& image) {
    const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
    const int colours = image.channels >= 3 ? 3 : 1;
    std::vector<float> out(n);
    for (std::size_t p = 0; p < n; ++p) {
        float sum = 0.0f;
        for (int c = 0; c < colours; ++c) sum += image.pixels[p * image.channels + c];
        out[p] = sum / static_cast<float>(colours);
    }
    return out;
}

}  // namespace

std::vector<std::span<const float>> SlInput::plane_spans() const {
    std::vector<std::span<const float>> spans;
    for (const std::vector<float>& p : planes) spans.emplace_back(p);
    return spans;
}

std::string pattern_file_name(std::size_t k) { return fmt::format("pattern_{:03d}.png", k); }

SlInput read_sl_frame(const fs::path& exr_path) {
    tof::FrameFile file = tof::read_frame_file(exr_path);
    const sim::Params root = sim::Params::root(file.metadata, file.metadata_name);
    const std::string type = root.string("sensor_type");
    if (type != "structured_light") {
        root.fail_value("sensor_type", "must be \"structured_light\"");
    }
    SlInput in;
    in.calibration = read_sl_calibration(file.metadata, file.metadata_name);
    const sim::CameraModel& camera = in.calibration.camera;
    if (file.frame.width() != camera.width() || file.frame.height() != camera.height()) {
        throw sim::ConfigError(file.exr_name, "",
                               fmt::format("is {}x{}, the sidecar says {}x{}", file.frame.width(),
                                           file.frame.height(), camera.width(), camera.height()));
    }
    for (std::size_t k = 0; k < in.calibration.patterns.size(); ++k) {
        const std::string name = fmt::format("pattern.{}", k);
        const sim::Channel* c = file.frame.find(name);
        if (c == nullptr) {
            throw sim::ConfigError(
                file.exr_name, "",
                fmt::format("has no channel {} (the sidecar's /patterns/names lists {} patterns)",
                            name, in.calibration.patterns.size()));
        }
        in.planes.push_back(channel_values(*c));
    }
    auto u = float_channel(file.frame, "proj.u");
    auto z = float_channel(file.frame, "Z");
    auto shadow = float_channel(file.frame, "mask.proj_shadow");
    if (u && z && shadow) in.truth = SlTruth{std::move(*u), std::move(*z), std::move(*shadow)};
    in.metadata = std::move(file.metadata);
    in.source = file.exr_name;
    return in;
}

SlInput read_sl_folder(const fs::path& dir, const fs::path& calib_path) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
        throw sim::IoError(fmt::format("{}: not a folder of captured images", dir.string()));
    }
    SlInput in;
    in.metadata = sim::read_json_file(calib_path.string());
    in.calibration = read_sl_calibration(in.metadata, calib_path.string());
    const int width = in.calibration.camera.width();
    const int height = in.calibration.camera.height();
    for (std::size_t k = 0; k < in.calibration.patterns.size(); ++k) {
        const fs::path path = dir / pattern_file_name(k);
        if (!fs::exists(path, ec)) {
            throw sim::ConfigError(
                path.string(), "",
                fmt::format("is missing: the calibration's pattern stack has {} patterns "
                            "(pattern_000.png .. {}, \"{}\")",
                            in.calibration.patterns.size(),
                            pattern_file_name(in.calibration.patterns.size() - 1),
                            in.calibration.patterns.names()[k]));
        }
        const sim::ImageF image = sim::read_image(path);
        if (image.width != width || image.height != height) {
            throw sim::ConfigError(path.string(), "",
                                   fmt::format("is {}x{}, the calibration's camera is {}x{}",
                                               image.width, image.height, width, height));
        }
        in.planes.push_back(grey_values(image));
    }
    in.source = dir.string();
    return in;
}

}  // namespace depthsim::estimators::structured_light
