// Structured-light benchmark: the projector's whole pattern stack from one path-
// tracing pass (sensors/structured_light/pattern_signals.h) against rendering the
// camera once per pattern (render_image with the projector showing that pattern), on
// the ~100k-triangle benchmark scene lit by the projector and ambient light:
//
//   direct     640x480 camera, 1 sample per pixel, max_bounces 1;
//   bounces    320x240 camera, 4 samples per pixel, max_bounces 3;
//
// both with a 1024x768 projector showing Gray code of columns and rows with inverses
// plus white and black (42 patterns; --quick: 256x192, 34 patterns), and the structured_light
// sensor's whole capture (pixel model with noise for every pattern, ground truth with proj.u/v and
// the shadow mask) of the direct configuration, in frames per second.
//
//   depthsim_bench_sl [--quick] [--reps N] [--warmup N]
//
//   --quick     a quarter of each resolution, 1 repetition (a CTest smoke run)
//
// The exit status is non-zero only on bad arguments or if the one-pass stack differs
// from the per-pattern renders by more than rounding (1e-12 relative): then the
// timings would not compare the same work. It never fails on time.

#include "sensors/camera/camera_image.h"
#include "sensors/camera/lens.h"
#include "sensors/pixel/sensor_array.h"
#include "sensors/registry.h"
#include "sensors/structured_light/pattern_signals.h"
#include "sensors/structured_light/patterns.h"
#include "sensors/structured_light/projector.h"
#include "sim/error.h"
#include "sim/lens_params.h"
#include "sim/params.h"
#include "sim/pose.h"
#include "sim/scene.h"
#include "tests/bench/bench_scene.h"
#include "tests/bench/bench_timing.h"

#include <fmt/format.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace depthsim::bench {
namespace {

using sensors::PatternImage;
using sensors::Projector;

constexpr std::size_t kTerrainTriangles = 96'000;

struct Options {
    int reps = 3;
    int warmup = 1;
    bool quick = false;
};

Options parse_options(int argc, char** argv) {
    Options o;
    for (int a = 1; a < argc; ++a) {
        const std::string flag = argv[a];
        if (flag == "--quick") {
            o.quick = true;
            o.reps = 1;
            o.warmup = 0;
        } else if (flag == "--reps" && a + 1 < argc) {
            o.reps = parse_count(flag, argv[++a]);
        } else if (flag == "--warmup" && a + 1 < argc) {
            o.warmup = parse_count(flag, argv[++a]);
        } else {
            throw sim::UsageError(fmt::format(
                "unknown or incomplete option '{}' (use --quick, --reps N, --warmup N)", flag));
        }
    }
    return o;
}

// The projector 15 cm beside the camera, toed in, covering the camera's view.
nlohmann::json projector_json(int width, int height) {
    return {{"width", width},  {"height", height},   {"intrinsics", {{"hfov_deg", 60}}},
            {"power_w", 20.0}, {"baseline_m", 0.15}, {"rotation_deg", {0, -2, 0}}};
}

nlohmann::json patterns_json() {
    return nlohmann::json::array({{{"type", "gray_code"}, {"axes", "both"}}});
}

struct Config {
    const char* label;
    double scale;
    int spp;
    int bounces;
};

// Times the stack against per-pattern renders; returns false if they disagree.
bool compare(const sim::Scene& scene, const sim::CameraModel& model, const Projector& projector,
             const std::vector<PatternImage>& images, const Config& c, const Options& o) {
    const sim::Params empty = sim::Params::root(nlohmann::json::object(), "bench");
    const sensors::SensorArray array = sensors::read_sensor_array(empty);
    const sensors::Lens lens =
        sensors::read_lens(std::nullopt, model.intrinsics().fx * array.pitch_m);
    sensors::ImageSettings settings;
    settings.samples_per_pixel = c.spp;
    settings.path.max_bounces = c.bounces;
    const sensors::SampleKey key{1, 0, 0};
    const sim::Affine3d pose = benchmark_pose();
    const std::size_t pixels = static_cast<std::size_t>(projector.width) * projector.height;
    sim::SceneDesc white;
    white.lights.emplace_back(projector.light(pose, std::vector<float>(pixels, 1.0f)));
    const sim::Emitters white_emitters(white);
    std::vector<const std::vector<float>*> values;
    for (const PatternImage& image : images) values.push_back(&image.values);
    std::vector<sim::SceneDesc> descs(images.size());
    std::vector<std::unique_ptr<sim::Emitters>> own;
    for (std::size_t k = 0; k < images.size(); ++k) {
        descs[k].lights.emplace_back(projector.light(pose, images[k].values));
        own.push_back(std::make_unique<sim::Emitters>(descs[k]));
    }
    sensors::PatternSignals stack;
    std::vector<sensors::CameraImage> direct(images.size());
    const auto run_stack = [&] {
        stack = sensors::render_pattern_signals(scene, model, lens, array, pose, settings, key,
                                                white_emitters, values);
    };
    const auto run_each = [&] {
        for (std::size_t k = 0; k < images.size(); ++k) {
            direct[k] =
                sensors::render_image(scene, model, lens, array, pose, settings, key, own[k].get());
        }
    };
    bool same = true;
    for (int threads : one_and_all_threads()) {
        tbb::task_arena arena(threads);
        for (const auto& [name, run] :
             {std::pair<const char*, std::function<void()>>{"one pass", run_stack},
              {"per pattern", run_each}}) {
            std::vector<double> ms;
            arena.execute([&] {
                for (int w = 0; w < o.warmup; ++w) run();
                for (int r = 0; r < o.reps; ++r) ms.push_back(time_ms(run));
            });
            const Timing t = summarize(ms);
            std::printf(
                "%-8s %dx%d spp %d bounces %d, %zu patterns, %-11s %d thread(s): "
                "%9.1f ms median, %9.1f min\n",
                c.label, model.width(), model.height(), c.spp, c.bounces, images.size(), name,
                threads, t.median_ms, t.min_ms);
        }
        double worst = 0.0;
        for (std::size_t k = 0; k < images.size(); ++k) {
            for (std::size_t i = 0; i < direct[k].signal_e.size(); ++i) {
                const double d = std::fabs(stack.signal_e[k][i] - direct[k].signal_e[i]);
                worst = std::max(worst, d / std::max(direct[k].signal_e[i], 1e-300));
            }
        }
        std::printf("%-8s one pass vs per pattern: largest relative difference %.2e\n", c.label,
                    worst);
        same =
            same &&
            worst <=
                1e-12;  // rounding only (tests/sensors/structured_light/pattern_signals_test.cpp)
    }
    return same;
}

void time_capture(const sim::Scene& scene, const sim::CameraModel& model,
                  const Projector& projector, std::size_t patterns, const Options& o) {
    const sim::Intrinsics& k = model.intrinsics();
    const sim::Distortion& d = model.distortion();
    const nlohmann::json block = {
        {"name", "sl"},
        {"type", "structured_light"},
        {"width", model.width()},
        {"height", model.height()},
        {"intrinsics", {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}}},
        {"distortion", sim::distortion_json(d)},
        {"pose", {{"world_from_camera", sim::matrix4_json(benchmark_pose().matrix())}}},
        {"pixel", {{"read_noise_e", 4.0}}},
        {"projector", projector_json(projector.width, projector.height)},
        {"patterns", patterns_json()},
        {"render", {{"samples_per_pixel", 1}, {"max_bounces", 1}}}};
    const auto sensor = sensors::make_sensor(sim::Params::root(block, "bench"));
    sensors::FrameRequest request;
    for (int threads : one_and_all_threads()) {
        std::vector<double> ms;
        tbb::task_arena(threads).execute([&] {
            for (int w = 0; w < o.warmup; ++w) sensor->capture(scene, request);
            for (int r = 0; r < o.reps; ++r) {
                ms.push_back(time_ms([&] { sensor->capture(scene, request); }));
            }
        });
        const Timing t = summarize(ms);
        std::printf(
            "capture  %dx%d, %zu patterns, noise and ground truth, %d thread(s): %.1f ms "
            "median (%.2f fps), %.1f min\n",
            model.width(), model.height(), patterns, threads, t.median_ms, 1000.0 / t.median_ms,
            t.min_ms);
    }
}

int run(int argc, char** argv) {
    const Options o = parse_options(argc, argv);
    const double q = o.quick ? 0.25 : 1.0;
    const sim::CameraModel full = make_left_camera();
    SceneStats stats;
    sim::SceneDesc desc = make_benchmark_scene(full, benchmark_pose(), kTerrainTriangles,
                                               DEPTHSIM_TEST_DATA_DIR "/gltf", stats);
    desc.lights.emplace_back(sim::AmbientLight{sim::Spectrum::Constant(0.02)});
    const sim::Scene scene(std::move(desc));
    const Projector projector = sensors::read_projector(sim::Params::root(
        projector_json(static_cast<int>(1024 * q), static_cast<int>(768 * q)), "bench"));
    const std::vector<PatternImage> images =
        sensors::read_pattern_stack(sim::Params::root({{"patterns", patterns_json()}}, "bench"),
                                    projector.width, projector.height)
            .render(projector.width, projector.height);
    std::printf("scene: %zu triangles; %d threads available\n", stats.total_triangles(),
                tbb::info::default_concurrency());
    bool same = true;
    for (const Config& c : {Config{"direct", 1.0, 1, 1}, Config{"bounces", 0.5, 4, 3}}) {
        const sim::CameraModel model = scaled_left_camera(c.scale * q);
        same = compare(scene, model, projector, images, c, o) && same;
    }
    time_capture(scene, scaled_left_camera(q), projector, images.size(), o);
    if (!same) {
        std::fprintf(stderr, "depthsim_bench_sl: one pass and per-pattern renders differ\n");
        return 1;
    }
    return 0;
}

}  // namespace
}  // namespace depthsim::bench

int main(int argc, char** argv) {
    try {
        return depthsim::bench::run(argc, argv);
    } catch (const depthsim::sim::UsageError& e) {
        std::fprintf(stderr, "depthsim_bench_sl: %s\n", e.what());
        return 2;
    } catch (const depthsim::sim::Error& e) {
        std::fprintf(stderr, "depthsim_bench_sl: %s\n", e.what());
        return 1;
    }
}
