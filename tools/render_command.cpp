// depthsim render [SCENE.json] [--out DIR] [--frames A:B] [--threads N] [--seed S]
//
// Loads and validates the scene and every sensor before anything is written, then
// renders frames A..B-1 of every sensor into OUT/<sensor>/[<view>/]<frame>.*.

#include "scenes/scene_file.h"
#include "sim/error.h"
#include "tools/commands.h"
#include "tools/progress.h"
#include "tools/render_scene.h"

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

namespace depthsim::tools {

namespace fs = std::filesystem;

namespace {

struct RenderArgs {
    std::string scene;
    std::string out = "out";
    std::string frames;
    int threads = 0;
    std::int64_t seed = 0;
    CLI::Option* seed_option = nullptr;
};

struct FrameRange {
    std::int64_t begin = 0;
    std::int64_t end = 1;
};

std::optional<std::int64_t> parse_int(std::string_view text) {
    std::int64_t value = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
    return value;
}

// "A:B" is the half-open range [A, B) (so shards "0:100" and "100:200" compose),
// "A:" runs to the end, ":B" starts at 0, "N" is the single frame N.
FrameRange parse_frames(const std::string& text, std::int64_t count) {
    const std::string expectation = fmt::format(
        "--frames {}: expected A:B (frames A to B-1), A:, :B or N, with 0 <= A < B <= {} "
        "(the scene's frames.count)",
        text, count);
    FrameRange range{0, count};
    if (text.empty()) return range;
    const std::size_t colon = text.find(':');
    if (colon == std::string::npos) {
        const auto n = parse_int(text);
        if (!n) throw sim::UsageError(expectation);
        range = {*n, *n + 1};
    } else {
        const std::string a = text.substr(0, colon);
        const std::string b = text.substr(colon + 1);
        const auto begin = a.empty() ? std::optional<std::int64_t>(0) : parse_int(a);
        const auto end = b.empty() ? std::optional<std::int64_t>(count) : parse_int(b);
        if (!begin || !end) throw sim::UsageError(expectation);
        range = {*begin, *end};
    }
    if (range.begin < 0 || range.begin >= range.end || range.end > count) {
        throw sim::UsageError(expectation);
    }
    return range;
}

void run_render(const RenderArgs& args) {
    const fs::path scene_path =
        args.scene.empty() ? scenes::builtin_scene_path("default") : fs::path(args.scene);
    std::optional<tbb::global_control> threads;
    if (args.threads > 0) {
        threads.emplace(tbb::global_control::max_allowed_parallelism,
                        static_cast<std::size_t>(args.threads));
    }
    LoadedScene loaded = load_scene(scene_path);
    const std::uint64_t seed =
        args.seed_option->count() > 0 ? static_cast<std::uint64_t>(args.seed) : loaded.file.seed;
    const FrameRange range = parse_frames(args.frames, loaded.file.frames.count);
    for (const std::string& warning : loaded.file.warnings) {
        std::fprintf(stderr, "warning: %s\n", warning.c_str());
    }
    const std::size_t sensor_count = loaded.sensors.size();
    const fs::path out(args.out);
    const std::int64_t total = (range.end - range.begin) * static_cast<std::int64_t>(sensor_count);
    Progress progress("render", total);
    progress.update(0, "");
    const std::map<std::string, std::vector<fs::path>> written = render_scene(
        std::move(loaded), out, range.begin, range.end, seed,
        [&](std::int64_t done, const std::string& detail) { progress.update(done, detail); });
    progress.finish();

    std::printf("depthsim: rendered %lld frame(s) of %zu sensor(s) from %s (seed %llu) into %s\n",
                static_cast<long long>(range.end - range.begin), sensor_count,
                scene_path.string().c_str(), static_cast<unsigned long long>(seed),
                out.string().c_str());
    for (const auto& [dir, files] : written) {
        constexpr std::size_t kListed = 4;
        std::printf("  %s/\n", dir.c_str());
        for (std::size_t i = 0; i < files.size() && i < kListed; ++i) {
            std::printf("    %s\n", files[i].filename().string().c_str());
        }
        if (files.size() > kListed) std::printf("    ... %zu files in all\n", files.size());
    }
}

}  // namespace

void add_render_command(CLI::App& app, int& exit_code) {
    auto args = std::make_shared<RenderArgs>();
    CLI::App* render = app.add_subcommand(
        "render", "Render a scene file (default: the built-in default scene) into DIR");
    render->add_option("scene", args->scene, "Scene file (JSON); omit for the built-in scene");
    render->add_option("--out,-o", args->out, "Output folder")->capture_default_str();
    render->add_option("--frames", args->frames,
                       "Frames to render: A:B is A..B-1, A: to the end, N one frame "
                       "(default: all frames of the scene)");
    render->add_option("--threads", args->threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(1, 4096));
    args->seed_option = render->add_option("--seed", args->seed, "Override the scene's seed")
                            ->check(CLI::NonNegativeNumber);
    render->callback([args, &exit_code] {
        run_render(*args);
        exit_code = 0;
    });
}

}  // namespace depthsim::tools
