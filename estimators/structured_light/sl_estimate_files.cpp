#include "estimators/structured_light/sl_estimate_files.h"

#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/frame_io.h"
#include "sim/png_io.h"
#include "sim/preview.h"

#include <fmt/format.h>

#include <memory>

namespace depthsim::estimators::structured_light {

namespace fs = std::filesystem;

fs::path default_estimate_path(const fs::path& input) {
    fs::path clean = input;
    if (!clean.has_filename()) clean = clean.parent_path();  // "dir/" -> "dir"
    fs::path out = clean;
    out.replace_filename(clean.stem().string() + "_sl_estimate.exr");
    return out;
}

std::vector<fs::path> estimate_file_paths(const fs::path& exr_path) {
    fs::path json = exr_path;
    json.replace_extension(".json");
    fs::path png = exr_path;
    png.replace_filename(exr_path.stem().string() + "_preview.png");
    return {exr_path, json, png};
}

void write_estimate_files(sim::Frame& estimate, const fs::path& exr_path) {
    estimate.metadata()["channels"] = sim::channel_list_json(estimate);
    const std::vector<fs::path> paths = estimate_file_paths(exr_path);
    std::vector<std::unique_ptr<sim::AtomicFile>> files;
    for (const fs::path& p : paths) files.push_back(std::make_unique<sim::AtomicFile>(p));
    try {
        sim::write_exr(estimate, files[0]->temp_path());
    } catch (const sim::IoError& e) {
        throw sim::IoError(fmt::format("{}: cannot write EXR ({})", paths[0].string(), e.what()));
    }
    files[1]->write(estimate.metadata().dump(2) + "\n");
    try {
        sim::write_png(files[2]->temp_path(), estimate.width(), estimate.height(), 3,
                       sim::depth_preview(estimate.floats("Z"), estimate.width(), estimate.height()));
    } catch (const sim::IoError& e) {
        throw sim::IoError(fmt::format("{}: cannot write PNG ({})", paths[2].string(), e.what()));
    }
    try {
        for (auto& f : files) f->commit();
    } catch (const sim::IoError&) {
        for (auto& f : files) {
            std::error_code ignored;
            if (f->committed()) fs::remove(f->path(), ignored);
        }
        throw;
    }
}

}  // namespace depthsim::estimators::structured_light
