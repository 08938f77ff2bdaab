// depthsim render [SCENE.json] [--out DIR] [--frames A:B | --duration S] [--threads N] [--seed S]
//                 [--stats] [--stats-json FILE] [--realtime]
//
// Loads and validates the scene and every sensor before anything is written, then renders
// frames A..B-1 of every sensor into OUT/<sensor>/[<view>/]<frame>.*: the work is
// tools/pipeline/render_scene.h. docs/cli/render.md is the reference.

#include "scenes/scene_file.h"
#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/interrupt.h"
#include "tools/commands.h"
#include "tools/pipeline/cli_glue.h"
#include "tools/pipeline/frame_pacer.h"
#include "tools/pipeline/frame_range.h"
#include "tools/pipeline/render_scene.h"
#include "tools/pipeline/render_stats.h"
#include "tools/progress.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <vector>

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
    bool stats = false;
    std::string stats_json;
    bool realtime = false;
    double duration_s = 0.0;
    CLI::Option* duration_option = nullptr;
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

// Whether `path` is `dir` or below it, after resolving ".", ".." and links.
bool is_within(const fs::path& path, const fs::path& dir) {
    std::error_code ec;
    const fs::path p = fs::weakly_canonical(fs::absolute(path), ec);
    const fs::path d = fs::weakly_canonical(fs::absolute(dir), ec);
    const auto [end, unused] = std::mismatch(d.begin(), d.end(), p.begin(), p.end());
    return end == d.end();
}

// Checks before rendering that the --stats-json file can be written: not an input, not among
// the frames, not a folder, its folder creatable and writable (a temporary is written and
// removed).
void check_stats_json(const fs::path& path, const fs::path& scene_path,
                      const pipeline::LoadedScene& loaded, const fs::path& out) {
    pipeline::refuse_overwriting_inputs({path}, {scene_path}, "--stats-json", path);
    for (const auto& sensor : loaded.sensors) {
        if (is_within(path, out / sensor->name())) {
            throw sim::UsageError(fmt::format(
                "--stats-json {}: inside {}, where the frames of sensor \"{}\" go (choose "
                "another place)",
                path.string(), (out / sensor->name()).string(), sensor->name()));
        }
    }
    if (fs::is_directory(path)) {
        throw sim::OutputError(path.string() + ": cannot write: is a directory");
    }
    sim::AtomicFile probe(path);
    probe.write("");
}

void print_realtime_summary(const pipeline::PaceSummary& pace) {
    if (pace.frames < 2) {
        std::printf("%s\n", fmt::format("depthsim: realtime at {:g} Hz: {}, nothing to pace",
                                        pace.rate_hz, pace.frames == 1 ? "one frame" : "no frame")
                                .c_str());
        return;
    }
    const std::string missed =
        pace.late == 0
            ? fmt::format("no frame of {} missed its time", pace.frames)
            : fmt::format("{} of {} frames missed their time (the worst by {})", pace.late,
                          pace.frames, pipeline::duration_text(pace.worst_late_s));
    std::printf("%s\n", fmt::format("depthsim: realtime at {:g} Hz: {}; sustained {:.3g} fps",
                                    pace.rate_hz, missed, pace.fps())
                            .c_str());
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
    pipeline::RenderOptions options;
    if (args.duration_option->count() > 0) options.duration_s = args.duration_s;
    const bool own_clocks = pipeline::has_own_clocks(loaded, options);
    if (args.realtime && own_clocks) {
        throw sim::UsageError(
            "--realtime paces the scene's one clock (frames.rate_hz): it cannot be used with "
            "--duration or with sensors that have a \"clock\" of their own");
    }
    pipeline::SteadyPacerClock clock;
    std::optional<pipeline::FramePacer> pacer;
    if (args.realtime) pacer.emplace(pipeline::realtime_rate_hz(loaded), clock);
    const fs::path out(args.out);
    if (!args.stats_json.empty()) check_stats_json(args.stats_json, scene_path, loaded, out);
    for (const std::string& warning : loaded.file.warnings) {
        std::fprintf(stderr, "warning: %s\n", warning.c_str());
    }
    const std::size_t sensor_count = loaded.sensors.size();
    std::vector<pipeline::Shot> shots;
    if (own_clocks) {
        shots = pipeline::schedule(loaded, range.begin, range.end, seed, options);
        options.schedule = &shots;
    }
    const std::int64_t captures =
        own_clocks ? static_cast<std::int64_t>(shots.size())
                   : (range.end - range.begin) * static_cast<std::int64_t>(sensor_count);
    Progress progress("render", captures);
    progress.update(0, "");
    pipeline::RenderStats stats;
    options.on_step = [&](std::int64_t done, const std::string& detail) {
        progress.update(done, detail);
    };
    if (args.stats || !args.stats_json.empty()) options.stats = &stats;
    if (pacer) {
        options.pacer = &*pacer;
        options.on_late = [&](const std::string& line) {
            progress.print_above("warning: " + line);
        };
    }
    const std::map<std::string, std::vector<fs::path>> written =
        pipeline::render_scene(std::move(loaded), out, range.begin, range.end, seed, options);
    progress.finish();
    if (own_clocks) {
        std::printf(
            "depthsim: rendered %lld capture(s) of %zu sensor(s), each on its own clock, "
            "from %s (seed %llu) into %s\n",
            static_cast<long long>(captures), sensor_count, scene_path.string().c_str(),
            static_cast<unsigned long long>(seed), out.string().c_str());
    } else {
        std::printf(
            "depthsim: rendered %lld frame(s) of %zu sensor(s) from %s (seed %llu) into %s\n",
            static_cast<long long>(range.end - range.begin), sensor_count,
            scene_path.string().c_str(), static_cast<unsigned long long>(seed),
            out.string().c_str());
    }
    print_written(written);
    if (pacer) print_realtime_summary(pacer->summary());
    if (args.stats) std::printf("%s", pipeline::stats_table(stats).c_str());
    if (!args.stats_json.empty()) {
        sim::write_file_atomic(args.stats_json, pipeline::stats_json(stats).dump(2) + "\n");
    }
}

}  // namespace

void add_render_command(CLI::App& app, int& exit_code) {
    auto args = std::make_shared<RenderArgs>();
    CLI::App* render = app.add_subcommand(
        "render", "Render a scene file (default: the built-in default scene) into DIR");
    render->add_option("scene", args->scene, "Scene file (JSON); omit for the built-in scene");
    render->add_option("--out,-o", args->out, "Output folder")->capture_default_str();
    CLI::Option* frames_option =
        render->add_option("--frames", args->frames,
                           "Frames to render: A:B is A..B-1, A: to the end, N one frame "
                           "(default: all frames of the scene)");
    pipeline::add_threads_option(*render, args->threads);
    pipeline::add_memory_limit_option(*render);
    args->seed_option = render->add_option("--seed", args->seed, "Override the scene's seed")
                            ->check(CLI::NonNegativeNumber);
    render->add_flag("--stats", args->stats,
                     "Print each capture's time and its split (tracing, shading, ground truth, "
                     "sensor model, writing), and a summary");
    render
        ->add_option("--stats-json", args->stats_json,
                     "Also write those stats as JSON to FILE (docs/output-files.md)")
        ->type_name("FILE");
    args->duration_option =
        render
            ->add_option("--duration", args->duration_s,
                         "Render every frame of every sensor triggered in [0, S) seconds of "
                         "scene time, each sensor on its own clock")
            ->type_name("S")
            ->check(CLI::PositiveNumber)
            ->excludes(frames_option);
    render->add_flag("--realtime", args->realtime,
                     "Write frames at the scene's frames.rate_hz, warning of each late frame");
    render->callback([args, &exit_code] {
        run_render(*args);
        exit_code = 0;
    });
}

}  // namespace depthsim::tools
