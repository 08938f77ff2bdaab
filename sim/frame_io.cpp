#include "sim/frame_io.h"

#include "sim/atomic_file.h"
#include "sim/exr_io.h"
#include "sim/png_io.h"
#include "sim/preview.h"

#include <fmt/format.h>

namespace depthsim::sim {

namespace fs = std::filesystem;

std::string frame_stem(std::int64_t frame_index) { return fmt::format("{:06d}", frame_index); }

nlohmann::json channel_list_json(const Frame& frame) {
    nlohmann::json list = nlohmann::json::array();
    for (const Channel& c : frame.channels()) {
        list.push_back({{"name", c.name},
                        {"type", c.type() == ChannelType::kFloat32 ? "float32" : "uint32"},
                        {"unit", c.unit},
                        {"description", c.description}});
    }
    return list;
}

std::vector<fs::path> write_frame_files(Frame& frame, const fs::path& dir, std::int64_t frame_index,
                                        const std::string& suffix) {
    const std::string stem = frame_stem(frame_index) + suffix;
    std::vector<fs::path> written;

    frame.metadata()["channels"] = channel_list_json(frame);

    const fs::path exr = dir / (stem + ".exr");
    write_exr(frame, exr);
    written.push_back(exr);

    const fs::path json = dir / (stem + ".json");
    write_file_atomic(json, frame.metadata().dump(2) + "\n");
    written.push_back(json);

    if (frame.find("R") && frame.find("G") && frame.find("B")) {
        const fs::path png = dir / (stem + "_preview.png");
        write_png(png, frame.width(), frame.height(), 3,
                  image_preview(frame.floats("R"), frame.floats("G"), frame.floats("B"),
                                frame.width(), frame.height()));
        written.push_back(png);
    }
    const std::string raw_name = frame.metadata().value("preview_raw_channel", std::string("raw"));
    if (frame.find(raw_name) && frame.find(raw_name)->type() == ChannelType::kUint32) {
        const nlohmann::json& max = frame.metadata().value("adc_max_dn", nlohmann::json());
        const fs::path png = dir / (stem + "_raw_preview.png");
        write_png(png, frame.width(), frame.height(), 3,
                  raw_preview(frame.uints(raw_name), frame.width(), frame.height(),
                              max.is_number() ? max.get<double>() : 4095.0));
        written.push_back(png);
    }
    if (frame.find("Z")) {
        const fs::path png = dir / (stem + "_depth_preview.png");
        write_png(png, frame.width(), frame.height(), 3,
                  depth_preview(frame.floats("Z"), frame.width(), frame.height()));
        written.push_back(png);
    }
    return written;
}

}  // namespace depthsim::sim
