// depthsim render [SCENE.json] [--out DIR] [--frames A:B] [--threads N] [--seed S]
//
// Loads and validates the scene and every sensor before anything is written, then renders
// frames A..B-1 of every sensor into OUT/<sensor>/[<view>/]<frame>.*: the work is
// tools/pipeline/render_scene.h. docs/cli/render.md is the reference.

#include "scenes/scene_file.h"
#include "sim/interrupt.h"
#include "tools/commands.h"
#include "tools/pipeline/cli_glue.h"
#include "tools/pipeline/frame_range.h"
#include "tools/pipeline/render_scene.h"
#include "tools/progress.h"

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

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

void print_written(const std::map<std::string, std::vector<fs::path>>& written) {
    constexpr std::size_t kListed = 4;
    for (const auto& [dir, files] : written) {
        std::printf("  %s/\n", dir.c_str());
        for (std::size_t i = 0; i < files.size() && i < kListed; ++i) {
            std::printf("    %s\n", files[i].filename().string().c_str());
        }
        if (files.size() > kListed) std::printf("    ... %zu files in all\n", files.size());
    }
}

void run_render(const RenderArgs& args) {
    const fs::path scene_path =
        args.scene.empty() ? scenes::builtin_scene_path("default") : fs::path(args.scene);
    const pipeline::ThreadLimit limit(args.threads);
    const sim::InterruptHandlers interrupts;  // SIGINT/SIGTERM stop between pixel tiles
    pipeline::LoadedScene loaded = pipeline::load_scene(scene_path);
    const std::uint64_t seed =
        args.seed_option->count() > 0 ? static_cast<std::uint64_t>(args.seed) : loaded.file.seed;
    const pipeline::FrameRange range =
        pipeline::parse_frame_range(args.frames, loaded.file.frames.count);
    for (const std::string& warning : loaded.file.warnings) {
        std::fprintf(stderr, "warning: %s\n", warning.c_str());
    }
    const std::size_t sensor_count = loaded.sensors.size();
    const fs::path out(args.out);
    Progress progress("render",
                      (range.end - range.begin) * static_cast<std::int64_t>(sensor_count));
    progress.update(0, "");
    const std::map<std::string, std::vector<fs::path>> written = pipeline::render_scene(
        std::move(loaded), out, range.begin, range.end, seed,
        [&](std::int64_t done, const std::string& detail) { progress.update(done, detail); });
    progress.finish();
    std::printf("depthsim: rendered %lld frame(s) of %zu sensor(s) from %s (seed %llu) into %s\n",
                static_cast<long long>(range.end - range.begin), sensor_count,
                scene_path.string().c_str(), static_cast<unsigned long long>(seed),
                out.string().c_str());
    print_written(written);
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
    pipeline::add_threads_option(*render, args->threads);
    pipeline::add_memory_limit_option(*render);
    args->seed_option = render->add_option("--seed", args->seed, "Override the scene's seed")
                            ->check(CLI::NonNegativeNumber);
    render->callback([args, &exit_code] {
        run_render(*args);
        exit_code = 0;
    });
}

}  // namespace depthsim::tools
