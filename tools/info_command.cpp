// depthsim info FILE.exr | FILE.pfm | FILE.png | FILE.npy
//
// Prints the image size, every channel with its type, unit and statistics over
// finite values, and the sidecar metadata (FILE.json beside it, else the
// metadata stored in the EXR header); a PFM, PNG or .npy map (a prediction) is shown
// as one channel. Then the scores known for the file: <stem>.score.json written by
// `depthsim score` beside it, and any "score" / "error_vs_ground_truth" block of the
// sidecar (estimators/scoring/score_output.h).

#include "estimators/scoring/score_map.h"
#include "estimators/scoring/score_output.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/frame.h"
#include "sim/params.h"
#include "tools/commands.h"
#include "tools/pipeline/cli_glue.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>

namespace depthsim::tools {

namespace fs = std::filesystem;

namespace {

struct ChannelStats {
    double min = std::numeric_limits<double>::infinity();
    double max = -std::numeric_limits<double>::infinity();
    double sum = 0.0;
    std::size_t finite = 0;
    std::size_t total = 0;
};

template <class T>
ChannelStats stats_of(const std::vector<T>& values) {
    ChannelStats s;
    s.total = values.size();
    for (const T v : values) {
        const double x = static_cast<double>(v);
        if (!std::isfinite(x)) continue;
        s.min = std::min(s.min, x);
        s.max = std::max(s.max, x);
        s.sum += x;
        ++s.finite;
    }
    return s;
}

void print_channels(const sim::Frame& frame) {
    std::printf("%-12s %-8s %-12s %14s %14s %14s %10s\n", "channel", "type", "unit", "min", "max",
                "mean", "non-finite");
    for (const sim::Channel& c : frame.channels()) {
        const ChannelStats s = std::visit([](const auto& v) { return stats_of(v); }, c.data);
        const bool any = s.finite > 0;
        std::printf(
            "%-12s %-8s %-12s %14s %14s %14s %10zu\n", c.name.c_str(),
            c.type() == sim::ChannelType::kFloat32 ? "float32" : "uint32",
            c.unit.empty() ? "-" : c.unit.c_str(), any ? fmt::format("{:.6g}", s.min).c_str() : "-",
            any ? fmt::format("{:.6g}", s.max).c_str() : "-",
            any ? fmt::format("{:.6g}", s.sum / s.finite).c_str() : "-", s.total - s.finite);
    }
}

// A PFM, PNG or .npy map as a one-channel frame ("value"), values as stored.
sim::Frame read_any(const fs::path& path) {
    std::string ext = path.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".pfm" && ext != ".png" && ext != ".npy") return sim::read_exr(path);
    const estimators::scoring::ScoreMap map = estimators::scoring::read_score_map(
        path.string(), estimators::scoring::MapKind::kDepth, 1.0);
    sim::Frame frame(map.width, map.height);
    frame.add(sim::Channel{"value", "", "the map (0 in integer files shown as +inf)", map.values});
    return frame;
}

void run_info(const std::string& file) {
    const fs::path path(file);
    const sim::Frame frame = read_any(path);
    std::printf("%s: %d x %d, %zu channels\n", file.c_str(), frame.width(), frame.height(),
                frame.channels().size());
    print_channels(frame);
    fs::path sidecar = path;
    sidecar.replace_extension(".json");
    nlohmann::json metadata = frame.metadata();
    std::string source = "EXR header";
    if (fs::exists(sidecar)) {
        metadata = sim::read_json_file(sidecar.string());
        source = sidecar.string();
    }
    if (!metadata.empty()) {
        std::printf("metadata (%s):\n%s\n", source.c_str(), metadata.dump(2).c_str());
    }
    const std::string scores = estimators::scoring::describe_stored_scores(path);
    if (!scores.empty()) std::fputs(scores.c_str(), stdout);
}

}  // namespace

void add_info_command(CLI::App& app, int& exit_code) {
    auto file = std::make_shared<std::string>();
    CLI::App* info = app.add_subcommand(
        "info", "Describe a frame or prediction: channels, metadata and stored scores");
    info->add_option("file", *file, "An EXR frame (or any EXR), or a PFM / PNG / .npy map")
        ->required();
    pipeline::add_memory_limit_option(*info);
    info->callback([file, &exit_code] {
        run_info(*file);
        exit_code = 0;
    });
}

}  // namespace depthsim::tools
