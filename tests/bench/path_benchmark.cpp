// Path-tracing benchmark (the light-transport issue's): depthsim's render_image
// path-tracing a 640x480 frame (OpenCV's calibrated sample lens, box filter, N samples
// per pixel) with 1 and 3 bounces on the ~100k-triangle benchmark scene lit by a point
// light and a uniform sky, against raw Embree loops in the same process that trace the
// same number of incoherent rays (closest-hit = the frame's closest-hit queries,
// occlusion = its shadow rays) on the same RTCScene and do nothing else. The ratio
// depthsim / raw is what depthsim spends per ray beyond Embree's traversal (camera
// model, shading, BSDF and light sampling, RNG, bookkeeping). Median and minimum over
// repetitions, 1 thread and all threads. It reports; it never fails on time.
//
//   depthsim_bench_path [--quick] [--reps N] [--warmup N] [--spp N] [--bounces N]
//                       [--threads N] [--only TEXT]
//
//   --quick      160x120, 1 spp, 1 repetition after 1 warm-up run (a CTest smoke run)
//   --reps N     timed repetitions of every variant (default 5)
//   --warmup N   untimed runs of every variant first (default 1)
//   --spp N      samples per pixel (default 3: ~1.7 s (1 bounce) and ~1.8 s (3 bounces)
//                per frame on one thread of the 2-core development machine)
//   --bounces N  only the configuration with max_bounces N (default: 1 and 3)
//   --threads N  only this thread count (default: 1 and all)
//   --only TEXT  time only variants whose label contains TEXT (for profiling)
//
// The raw rays are shaped like the frame's (tests/bench/path_rays.h): camera rays
// jittered over each pixel, cosine-distributed bounce rays from the surfaces they hit,
// shadow segments toward the point light and unbounded shadow rays toward the sky,
// generated once before timing. Variants are timed round-robin (one run of each,
// repeated), so a burst of load from another process hits all of them alike; the
// minimum is the least disturbed estimate. The exit status is non-zero only on bad
// arguments or if depthsim's ray counts change between runs (then the comparison
// would be between different amounts of work).

#include "sensors/camera/camera_image.h"
#include "sensors/camera/lens.h"
#include "sensors/pixel/sensor_array.h"
#include "sim/error.h"
#include "sim/params.h"
#include "sim/scene.h"
#include "tests/bench/bench_scene.h"
#include "tests/bench/bench_timing.h"
#include "tests/bench/path_rays.h"
#include "tests/bench/raw_embree_trace.h"

#include <fmt/format.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::bench {
namespace {

// ~96k terrain triangles + ~3.8k in the glTF instances + 2 ground = ~100k.
constexpr std::size_t kTerrainTriangles = 96'000;
constexpr std::uint64_t kSeed = 1;

// Lighting: a lamp 6 m above the terrain, off to the camera's right, so that the hills
// and models cast shadows, and a dim uniform sky. Radiometric values only set the image
// brightness, not the work.
const sim::Vec3d kLightPosition(3.0, 6.0, 2.0);
const sim::Spectrum kLightPower = sim::make_spectrum(150.0, 150.0, 150.0, 60.0);   // W
const sim::Spectrum kSkyRadiance = sim::make_spectrum(0.02, 0.025, 0.035, 0.005);  // W/(m^2 sr)

struct Options {
    int reps = 5;
    int warmup = 1;
    int spp = 3;
    bool quick = false;
    int bounces = 0;  // 0: both configurations
    int threads = 0;  // 0: 1 and all
    std::string only;
};

Options parse_options(int argc, char** argv) {
    Options options;
    std::optional<int> spp;
    for (int a = 1; a < argc; ++a) {
        const std::string flag = argv[a];
        const bool has_value = a + 1 < argc;
        if (flag == "--quick") {
            options.quick = true;
            options.reps = 1;
            options.warmup = 1;
        } else if (flag == "--spp" && has_value) {
            spp = parse_count(flag, argv[++a]);
        } else if (flag == "--bounces" && has_value) {
            options.bounces = parse_count(flag, argv[++a]);
        } else if (flag == "--threads" && has_value) {
            options.threads = parse_count(flag, argv[++a]);
        } else if (!read_timing_flag(argc, argv, a, {options.reps, options.warmup, options.only})) {
            throw sim::UsageError(fmt::format(
                "unknown or incomplete option '{}' (use --quick, --reps N, --warmup N, --spp N, "
                "--bounces N, --threads N, --only TEXT)",
                flag));
        }
    }
    options.spp = spp ? *spp : (options.quick ? 1 : options.spp);
    return options;
}

// The benchmark camera, or for --quick the same lens at a quarter of the resolution.
sim::CameraModel make_camera(bool quick) {
    return quick ? scaled_left_camera(0.25) : make_left_camera();
}

// The benchmark scene, lit, with the terrain (and ground plane) a rough dielectric.
sim::SceneDesc make_lit_scene(const sim::CameraModel& model, const sim::Affine3d& pose,
                              SceneStats& stats) {
    sim::SceneDesc desc =
        make_benchmark_scene(model, pose, kTerrainTriangles, DEPTHSIM_TEST_DATA_DIR "/gltf", stats);
    sim::Material& terrain = desc.materials[0];
    terrain.model = sim::SurfaceModel::kGltf;
    terrain.metallic = 0.0;
    terrain.roughness = 0.7;
    desc.lights.push_back(sim::PointLight{kLightPosition, kLightPower, {}});
    desc.lights.push_back(sim::AmbientLight{kSkyRadiance});
    return desc;
}

// A default monochrome sensor, as a camera block without "pixel" gets it.
sensors::SensorArray default_sensor_array() {
    return sensors::read_sensor_array(sim::Params::root(nlohmann::json::object(), "bench"));
}

enum class Kind { kDepthsim, kRawClosest, kRawShadow };

struct Variant {
    std::string label;
    Kind kind;
    std::optional<RawCall> call;  // raw variants
    std::function<void()> run;
};

// One configuration: the frame's settings, its ray counts and the raw rays.
struct Config {
    int bounces = 1;
    sensors::ImageSettings settings;
    sim::PathStats stats;  // of the first render; every later render must match
    RawRaySet raw;
    std::size_t raw_closest_hits = 0;
    std::size_t raw_shadow_blocked = 0;
    std::uint64_t total_rays() const { return stats.rays + stats.shadow_rays; }
};

// One row of the summary.
struct Result {
    int bounces = 0;
    int threads = 0;
    std::uint64_t rays = 0;
    double depthsim_ms = 0.0;
    double raw_ms = 0.0;
    std::string raw_label;
};

struct Setup {
    const sim::Scene& scene;
    const sim::CameraModel& model;
    const sensors::Lens& lens;
    const sensors::SensorArray& array;
    const sim::Affine3d& pose;
    int spp;
};

sensors::ImageSettings image_settings(int bounces, int spp) {
    sensors::ImageSettings settings;
    settings.samples_per_pixel = spp;
    settings.filter = sensors::PixelFilter::kBox;
    settings.path.max_bounces = bounces;
    settings.path.russian_roulette = true;
    settings.path.roulette_after = 3;
    settings.exposure_s = 0.01;
    return settings;
}

sensors::CameraImage render(const Setup& f, const sensors::ImageSettings& settings) {
    return sensors::render_image(f.scene, f.model, f.lens, f.array, f.pose, settings,
                                 sensors::SampleKey{kSeed, 0, 0});
}

// Renders once (untimed) for the ray counts and prints what the image looks like.
Config prepare(const Setup& f, int bounces) {
    Config c;
    c.bounces = bounces;
    c.settings = image_settings(bounces, f.spp);
    const sensors::CameraImage image = render(f, c.settings);
    c.stats = image.stats;
    double sum = 0.0;
    std::size_t lit = 0;
    for (const sim::Spectrum& l : image.radiance) {
        sum += sim::luminance(l);
        lit += l.maxCoeff() > 0.0;
    }
    const double pixels = static_cast<double>(image.radiance.size());
    const double paths = pixels * f.spp;
    fmt::print("\n== max_bounces {} (Russian roulette after {}), {} spp, box filter ==\n", bounces,
               c.settings.path.roulette_after, f.spp);
    fmt::print(
        "depthsim frame: {} closest-hit + {} shadow rays = {} ({:.2f} + {:.2f} per path); "
        "{:.1f}% of pixels lit, mean luminance {:.3g} W/(m^2 sr)\n",
        c.stats.rays, c.stats.shadow_rays, c.total_rays(), c.stats.rays / paths,
        c.stats.shadow_rays / paths, 100.0 * lit / pixels, sum / pixels);
    return c;
}

// Generates the raw baseline's rays for the frame's counts (untimed) and prints their mix.
void add_raw_rays(const Setup& f, Config& c) {
    const auto t0 = std::chrono::steady_clock::now();
    PathRayRequest request;
    request.samples_per_pixel = f.spp;
    request.max_bounces = c.bounces;
    request.light_position = kLightPosition;
    request.closest_rays = c.stats.rays;
    request.shadow_rays = c.stats.shadow_rays;
    request.seed = kSeed;
    c.raw = make_path_rays(f.scene, f.model, f.pose, request);
    const double gen_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    c.raw_closest_hits =
        trace_closest_raw(f.scene.tracer().native_scene(), c.raw.closest, RawCall::kSingle);
    c.raw_shadow_blocked =
        trace_shadow_raw(f.scene.tracer().native_scene(), c.raw.shadow, RawCall::kSingle);
    const RayMix& m = c.raw.mix;
    fmt::print(
        "raw rays (generated in {:.2f} s from {} Lambertian paths, thinned evenly to the same "
        "counts): closest {} camera + {} bounce ({:.1f}% hit); shadow {} to light + {} to sky "
        "({:.1f}% blocked)\n",
        gen_s, m.generated_paths, m.camera, m.bounce,
        100.0 * c.raw_closest_hits / std::max<std::size_t>(1, c.raw.closest.size()), m.to_light,
        m.to_sky, 100.0 * c.raw_shadow_blocked / std::max<std::size_t>(1, c.raw.shadow.size()));
}

std::vector<Variant> make_variants(const Setup& f, const Config& c, bool& counts_changed) {
    std::vector<Variant> variants;
    variants.push_back({"depthsim render_image", Kind::kDepthsim, std::nullopt, [&] {
                            const sensors::CameraImage image = render(f, c.settings);
                            if (image.stats.rays != c.stats.rays ||
                                image.stats.shadow_rays != c.stats.shadow_rays) {
                                counts_changed = true;
                            }
                        }});
    void* native = f.scene.tracer().native_scene();
    for (RawCall call : {RawCall::kSingle, RawCall::kStream64}) {
        variants.push_back({std::string(raw_call_name(call, false)), Kind::kRawClosest, call,
                            [&, native, call] { trace_closest_raw(native, c.raw.closest, call); }});
        variants.push_back({std::string(raw_call_name(call, true)), Kind::kRawShadow, call,
                            [&, native, call] { trace_shadow_raw(native, c.raw.shadow, call); }});
    }
    return variants;
}

int find(const std::vector<Variant>& variants, Kind kind, std::optional<RawCall> call) {
    for (std::size_t k = 0; k < variants.size(); ++k) {
        if (variants[k].kind == kind && variants[k].call == call) return static_cast<int>(k);
    }
    return -1;
}

// The raw totals (closest + shadow share) of each call type, and the best of them.
struct RawTotal {
    std::string label;
    double min_ms = 0.0;
    double median_ms = 0.0;
};

std::vector<RawTotal> raw_totals(const std::vector<Variant>& variants,
                                 const std::vector<Timing>& timings) {
    std::vector<RawTotal> totals;
    for (RawCall call : {RawCall::kSingle, RawCall::kStream64}) {
        const int closest = find(variants, Kind::kRawClosest, call);
        const int shadow = find(variants, Kind::kRawShadow, call);
        if (closest < 0 || shadow < 0) continue;
        totals.push_back({call == RawCall::kSingle ? "rtcIntersect1 + rtcOccluded1"
                                                   : "rtcIntersect1M + rtcOccluded1M (64)",
                          timings[closest].min_ms + timings[shadow].min_ms,
                          timings[closest].median_ms + timings[shadow].median_ms});
    }
    return totals;
}

std::optional<Result> print_table(const Config& c, const std::vector<Variant>& variants,
                                  const std::vector<Timing>& timings, int threads) {
    fmt::print("\n{} bounce{}, {} thread{}\n", c.bounces, c.bounces == 1 ? "" : "s", threads,
               threads == 1 ? "" : "s");
    fmt::print("  {:<40} {:>10} {:>11} {:>10} {:>9}\n", "variant", "rays", "median ms", "min ms",
               "Mrays/s");
    for (std::size_t k = 0; k < variants.size(); ++k) {
        const std::size_t rays = variants[k].kind == Kind::kDepthsim     ? c.total_rays()
                                 : variants[k].kind == Kind::kRawClosest ? c.raw.closest.size()
                                                                         : c.raw.shadow.size();
        fmt::print("  {:<40} {:>10} {:>11.1f} {:>10.1f} {:>9.2f}\n", variants[k].label, rays,
                   timings[k].median_ms, timings[k].min_ms, rays / (timings[k].min_ms * 1e3));
    }
    const std::vector<RawTotal> totals = raw_totals(variants, timings);
    for (const RawTotal& t : totals) {
        fmt::print("  {:<40} {:>10} {:>11.1f} {:>10.1f} {:>9.2f}\n", "= raw " + t.label,
                   c.total_rays(), t.median_ms, t.min_ms, c.total_rays() / (t.min_ms * 1e3));
    }
    const int ds = find(variants, Kind::kDepthsim, std::nullopt);
    if (ds < 0 || totals.empty()) return std::nullopt;
    const auto best =
        std::min_element(totals.begin(), totals.end(),
                         [](const auto& a, const auto& b) { return a.min_ms < b.min_ms; });
    const double ds_ms = timings[ds].min_ms;
    const double rays = static_cast<double>(c.total_rays());
    fmt::print(
        "  => depthsim {:.0f} ms/frame = {:.2f} Mrays/s; raw Embree ({}) {:.0f} ms for the same "
        "rays = {:.2f} Mrays/s; ratio depthsim / raw = {:.2f} (min), {:.2f} (median): "
        "{:.0f} ns per ray on top of Embree's {:.0f} ns{}\n",
        ds_ms, rays / (ds_ms * 1e3), best->label, best->min_ms, rays / (best->min_ms * 1e3),
        ds_ms / best->min_ms, timings[ds].median_ms / best->median_ms,
        (ds_ms - best->min_ms) * 1e6 * threads / rays, best->min_ms * 1e6 * threads / rays,
        threads == 1 ? "" : " (thread-ns)");
    return Result{c.bounces, threads, c.total_rays(), ds_ms, best->min_ms, best->label};
}

void print_summary(const std::vector<Result>& results, int spp, const sim::CameraModel& model) {
    fmt::print("\nsummary: {}x{}, {} spp, minimum over repetitions; ratio = depthsim / raw\n",
               model.width(), model.height(), spp);
    fmt::print("  {:>7} {:>7} {:>7} {:>12} {:>11} {:>8} {:>12} {:>6}  {}\n", "bounces", "threads",
               "Mrays", "depthsim ms", "ds Mrays/s", "raw ms", "raw Mrays/s", "ratio",
               "best raw calls");
    for (const Result& r : results) {
        fmt::print("  {:>7} {:>7} {:>7.2f} {:>12.0f} {:>11.2f} {:>8.0f} {:>12.2f} {:>6.2f}  {}\n",
                   r.bounces, r.threads, r.rays * 1e-6, r.depthsim_ms,
                   r.rays / (r.depthsim_ms * 1e3), r.raw_ms, r.rays / (r.raw_ms * 1e3),
                   r.depthsim_ms / r.raw_ms, r.raw_label);
    }
}

std::vector<int> thread_counts(const Options& options) {
    if (options.threads > 0) return {options.threads};
    return one_and_all_threads();
}

void print_header(const Setup& setup, const SceneStats& stats, double build_s,
                  const Options& options) {
    fmt::print(
        "depthsim path-tracing benchmark: {}x{} camera (OpenCV left sample lens), "
        "pinhole f/{:.1f}, {} spp\n",
        setup.model.width(), setup.model.height(), setup.lens.f_number, setup.spp);
    fmt::print(
        "scene: {} triangles = {} terrain (glTF rough dielectric, roughness 0.7) + {} in {} glTF "
        "instances + 2 ground; built in {:.2f} s; point light at ({}, {}, {}) m + uniform sky\n",
        stats.total_triangles(), stats.terrain_triangles, stats.model_triangles,
        stats.model_instances, build_s, kLightPosition.x(), kLightPosition.y(), kLightPosition.z());
    fmt::print("{}; TBB {} threads by default\n",
               embree_description(setup.scene.tracer().native_scene()),
               tbb::info::default_concurrency());
    fmt::print(
        "timing: {} warm-up + {} timed runs per variant, round-robin; raw loops: "
        "tbb::parallel_for over fixed 4096-ray chunks\n",
        options.warmup, options.reps);
}

int run(const Options& options) {
    const sim::CameraModel model = make_camera(options.quick);
    const sim::Affine3d pose = benchmark_pose();
    SceneStats stats;
    const auto build_start = std::chrono::steady_clock::now();
    const sim::Scene scene(make_lit_scene(model, pose, stats));
    const double build_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();
    const sensors::SensorArray array = default_sensor_array();
    const sensors::Lens lens =
        sensors::read_lens(std::nullopt, model.intrinsics().fx * array.pitch_m);
    const Setup setup{scene, model, lens, array, pose, options.spp};

    print_header(setup, stats, build_s, options);

    std::vector<int> bounce_configs{1, 3};
    if (options.bounces > 0) bounce_configs = {options.bounces};
    std::vector<Result> results;
    bool counts_changed = false;
    for (int bounces : bounce_configs) {
        Config config = prepare(setup, bounces);
        std::vector<Variant> variants = make_variants(setup, config, counts_changed);
        if (!options.only.empty()) {
            std::erase_if(variants, [&](const Variant& v) {
                return v.label.find(options.only) == std::string::npos;
            });
        }
        // The raw rays are only made if a raw variant is timed (not when profiling depthsim).
        if (std::any_of(variants.begin(), variants.end(),
                        [](const Variant& v) { return v.kind != Kind::kDepthsim; })) {
            add_raw_rays(setup, config);
        }
        for (int threads : thread_counts(options)) {
            const auto result = print_table(
                config, variants, time_variants(variants, threads, options.warmup, options.reps),
                threads);
            if (result) results.push_back(*result);
        }
    }
    if (!results.empty()) print_summary(results, options.spp, model);
    std::fflush(stdout);
    if (counts_changed) {
        std::fprintf(stderr,
                     "depthsim_bench_path: render_image traced a different number of "
                     "rays in a repeated run (not deterministic)\n");
        return 1;
    }
    return 0;
}

}  // namespace
}  // namespace depthsim::bench

int main(int argc, char** argv) {
    return depthsim::bench::run_benchmark("depthsim_bench_path", [&] {
        return depthsim::bench::run(depthsim::bench::parse_options(argc, argv));
    });
}
