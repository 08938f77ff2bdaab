// Writing a stereo estimate all or none (see stereo_files.h).

#include "estimators/stereo/stereo_files.h"

#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/frame.h"
#include "sim/frame_io.h"
#include "sim/pfm_io.h"
#include "sim/png_io.h"
#include "sim/preview.h"

#include <fmt/format.h>

#include <memory>

namespace depthsim::estimators::stereo {

namespace fs = std::filesystem;

namespace {

sim::Frame as_frame(const StereoResult& result) {
    sim::Frame frame(result.width, result.height);
    std::span<float> d = frame.add_float("disparity", "px",
                                         "left-view disparity, x_right = x_left - d; +inf unknown");
    std::copy(result.disparity.begin(), result.disparity.end(), d.begin());
    std::span<float> c =
        frame.add_float("confidence", "", "peak ratio 1 - best cost / second-best cost; 0 invalid");
    std::copy(result.confidence.begin(), result.confidence.end(), c.begin());
    std::span<std::uint32_t> v =
        frame.add_uint("valid", "", "1 where the disparity passed every check (filled: 0)");
    std::copy(result.valid.begin(), result.valid.end(), v.begin());
    return frame;
}

// A preview with near (large disparity) red: depth_preview maps small values to red.
std::vector<std::uint8_t> preview(const StereoResult& result) {
    std::vector<float> negated(result.disparity.size());
    for (std::size_t i = 0; i < negated.size(); ++i) negated[i] = -result.disparity[i];
    return sim::depth_preview(negated, result.width, result.height);
}

}  // namespace

fs::path default_disparity_path(const fs::path& left) {
    fs::path out = left;
    out.replace_filename(left.stem().string() + "_disparity.pfm");
    return out;
}

std::vector<fs::path> disparity_file_paths(const fs::path& out) {
    fs::path json = out;
    json.replace_extension(".json");
    fs::path png = out;
    png.replace_filename(out.stem().string() + "_preview.png");
    return {out, json, png};
}

void write_disparity_files(const StereoResult& result, nlohmann::json metadata,
                           const fs::path& out) {
    const std::vector<fs::path> paths = disparity_file_paths(out);
    const bool exr = out.extension() == ".exr";
    sim::Frame frame = as_frame(result);
    if (exr) {
        metadata["channels"] = sim::channel_list_json(frame);
    } else {
        metadata["channels"] =
            nlohmann::json::array({{{"name", "disparity"},
                                    {"type", "float32"},
                                    {"unit", "px"},
                                    {"description", "PFM, rows bottom to top, +inf unknown"}}});
    }
    std::vector<std::unique_ptr<sim::AtomicFile>> files;
    for (const fs::path& p : paths) files.push_back(std::make_unique<sim::AtomicFile>(p));
    try {
        if (exr) {
            frame.metadata() = metadata;
            sim::write_exr(frame, files[0]->temp_path());
        } else {
            sim::write_pfm(files[0]->temp_path(), result.width, result.height, 1, result.disparity);
        }
    } catch (const sim::IoError& e) {
        throw sim::IoError(fmt::format("{}: cannot write ({})", paths[0].string(), e.what()));
    }
    files[1]->write(metadata.dump(2) + "\n");
    try {
        sim::write_png(files[2]->temp_path(), result.width, result.height, 3, preview(result));
    } catch (const sim::IoError& e) {
        throw sim::IoError(fmt::format("{}: cannot write PNG ({})", paths[2].string(), e.what()));
    }
    sim::commit_all(files);
}

}  // namespace depthsim::estimators::stereo
