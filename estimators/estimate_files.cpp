// Writing an estimate's map file, sidecar and preview all or none (see estimate_files.h).
// The temporaries of sim/atomic_file.h are written first, so a full disk or an unwritable
// folder leaves nothing; the renames, each atomic, come last.

#include "estimators/estimate_files.h"

#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/frame_io.h"
#include "sim/pfm_io.h"
#include "sim/png_io.h"
#include "sim/preview.h"

#include <fmt/format.h>

#include <memory>

namespace depthsim::estimators {

namespace fs = std::filesystem;

namespace {

// The sidecar's channel list of a PFM: the map alone.
nlohmann::json pfm_channel_list(const Estimate& estimate) {
    const sim::Channel& map = *estimate.maps.find(estimate.map_channel);
    const std::string description = estimate.kind == MapKind::kDisparity
                                        ? "PFM, rows bottom to top, +inf unknown"
                                        : "PFM, rows bottom to top; " + map.description;
    return nlohmann::json::array({{{"name", map.name},
                                   {"type", "float32"},
                                   {"unit", map.unit},
                                   {"description", description}}});
}

// Near red: depth_preview maps small values to red, so a disparity is negated first.
std::vector<std::uint8_t> preview(const Estimate& estimate) {
    const std::span<const float> map = estimate.maps.floats(estimate.map_channel);
    const int w = estimate.maps.width();
    const int h = estimate.maps.height();
    if (estimate.kind != MapKind::kDisparity) return sim::depth_preview(map, w, h);
    std::vector<float> negated(map.size());
    for (std::size_t i = 0; i < negated.size(); ++i) negated[i] = -map[i];
    return sim::depth_preview(negated, w, h);
}

void write_map(const Estimate& estimate, const fs::path& final_path, const fs::path& temp) {
    try {
        if (final_path.extension() == ".pfm") {
            const std::span<const float> map = estimate.maps.floats(estimate.map_channel);
            sim::write_pfm(temp, estimate.maps.width(), estimate.maps.height(), 1,
                           std::vector<float>(map.begin(), map.end()));
        } else {
            sim::write_exr(estimate.maps, temp);
        }
    } catch (const sim::IoError& e) {
        throw sim::OutputError(fmt::format("{}: cannot write ({})", final_path.string(), e.what()));
    }
}

}  // namespace

fs::path default_estimate_path(const fs::path& reference, std::string_view suffix) {
    const fs::path clean = reference.has_filename() ? reference : reference.parent_path();
    fs::path out = clean;
    out.replace_filename(clean.stem().string() + std::string(suffix));
    return out;
}

std::vector<fs::path> estimate_file_paths(const fs::path& out) {
    fs::path json = out;
    json.replace_extension(".json");
    fs::path png = out;
    png.replace_filename(out.stem().string() + "_preview.png");
    return {out, json, png};
}

bool is_estimate_file_name(const fs::path& out) {
    return (out.extension() == ".exr" || out.extension() == ".pfm") && !out.stem().empty();
}

void write_estimate_files(Estimate& estimate, const fs::path& out) {
    DS_CHECK(estimate.maps.find(estimate.map_channel) != nullptr, "no map channel {}",
             estimate.map_channel);
    nlohmann::json& meta = estimate.maps.metadata();
    meta["channels"] = out.extension() == ".pfm" ? pfm_channel_list(estimate)
                                                 : sim::channel_list_json(estimate.maps);
    const std::vector<fs::path> paths = estimate_file_paths(out);
    std::vector<std::unique_ptr<sim::AtomicFile>> files;
    for (const fs::path& p : paths) files.push_back(std::make_unique<sim::AtomicFile>(p));
    // write_exr, write_pfm and write_png are themselves atomic: written onto our
    // temporaries, and their errors renamed to the file the user asked for.
    write_map(estimate, paths[0], files[0]->temp_path());
    files[1]->write(meta.dump(2) + "\n");
    try {
        sim::write_png(files[2]->temp_path(), estimate.maps.width(), estimate.maps.height(), 3,
                       preview(estimate));
    } catch (const sim::IoError& e) {
        throw sim::OutputError(
            fmt::format("{}: cannot write PNG ({})", paths[2].string(), e.what()));
    }
    sim::commit_all(files);
}

}  // namespace depthsim::estimators
