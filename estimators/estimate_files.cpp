// Writing an estimate's EXR, sidecar and preview all or none (see estimate_files.h). The
// temporaries of sim/atomic_file.h are written first, so a full disk or an unwritable
// folder leaves nothing; the renames, each atomic, come last.

#include "estimators/estimate_files.h"

#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/frame_io.h"
#include "sim/png_io.h"
#include "sim/preview.h"

#include <fmt/format.h>

#include <memory>

namespace depthsim::estimators {

namespace fs = std::filesystem;

fs::path default_estimate_path(const fs::path& input, const std::string& suffix) {
    const fs::path clean = input.has_filename() ? input : input.parent_path();
    fs::path out = clean;
    out.replace_filename(clean.stem().string() + suffix + ".exr");
    return out;
}

std::vector<fs::path> estimate_file_paths(const fs::path& exr_path) {
    fs::path json = exr_path;
    json.replace_extension(".json");
    fs::path png = exr_path;
    png.replace_filename(exr_path.stem().string() + "_preview.png");
    return {exr_path, json, png};
}

void write_estimate_files(sim::Frame& estimate, const fs::path& exr_path,
                          const std::string& preview_channel) {
    estimate.metadata()["channels"] = sim::channel_list_json(estimate);
    const std::vector<fs::path> paths = estimate_file_paths(exr_path);
    std::vector<std::unique_ptr<sim::AtomicFile>> files;
    for (const fs::path& p : paths) files.push_back(std::make_unique<sim::AtomicFile>(p));
    // write_exr and write_png are themselves atomic: written onto our temporaries, and
    // their errors renamed to the file the user asked for.
    try {
        sim::write_exr(estimate, files[0]->temp_path());
    } catch (const sim::IoError& e) {
        throw sim::IoError(fmt::format("{}: cannot write EXR ({})", paths[0].string(), e.what()));
    }
    files[1]->write(estimate.metadata().dump(2) + "\n");
    try {
        sim::write_png(files[2]->temp_path(), estimate.width(), estimate.height(), 3,
                       sim::depth_preview(estimate.floats(preview_channel), estimate.width(),
                                          estimate.height()));
    } catch (const sim::IoError& e) {
        throw sim::IoError(fmt::format("{}: cannot write PNG ({})", paths[2].string(), e.what()));
    }
    sim::commit_all(files);
}

}  // namespace depthsim::estimators
