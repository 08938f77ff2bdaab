// Time-of-flight benchmark (the ToF issue's): the tof_cw sensor's whole capture() —
// transient rendering, correlation with every tap, the pixel model with noise, and
// (optionally) ground truth — on the ~100k-triangle benchmark scene, in frames per
// second, for the two configurations the issues name:
//
//   real time  640x480, 3 frequencies x 4 taps, direct light only (max_bounces 1),
//              1 sample per pixel, noise on: frames per second without the NIR sun (target:
//              >= 30 fps on the 2-core development machine) and with it, against a raw
//              Embree packet loop (rtcIntersect16 + rtcOccluded16) tracing the very packets
//              the capture traces (target: within 1.3x with the sun);
//   multipath  320x240, the same taps, 2 bounces, 16 samples per pixel: frames per second
//              (target: >= 3 fps), and the ratio to raw Embree loops tracing the same number
//              of incoherent rays (closest-hit and occlusion) on the same RTCScene.
//
// Both with and without the ground-truth channels (a hardware stand-in may not need
// them). The NIR sun is ambient light in the band: a delta light, one more shadow ray per
// vertex. The single-ray and stream baselines trace the transient pass's exact numbers of
// closest-hit and occlusion rays, shaped like a path tracer's (tests/bench/path_rays.h);
// the packet baseline traces the direct-light pass's own packets, recorded once (untimed,
// RawPacketSet). Reports median and minimum over repetitions, 1 thread and all threads; it
// never fails on time. The independent anchor (../shared/anchors/embree_minimal/tof_bench)
// is a separate program: run it in the same session and compare the ratios.
//
//   depthsim_bench_tof [--quick] [--reps N] [--warmup N] [--only TEXT] [--config TEXT]
//
//   --quick     a quarter of each resolution, 1 repetition (a CTest smoke run)
//   --reps N    timed repetitions of every variant (default 5)
//   --warmup N  untimed runs of every variant first (default 1)
//   --only TEXT time only variants whose label contains TEXT (for profiling)
//   --config TEXT  run only the configurations whose name contains TEXT ("real time",
//               "multipath")
//
// The exit status is non-zero only on bad arguments, if a repeated capture gives different
// taps, or if the recorded packets are not the transient pass's rays (then the timings would
// not compare the same work).

#include "sensors/registry.h"
#include "sensors/tof/cw_correlation_sink.h"
#include "sensors/tof/cw_tof_config.h"
#include "sensors/tof/transient.h"
#include "sim/error.h"
#include "sim/lens_params.h"
#include "sim/params.h"
#include "sim/pose.h"
#include "sim/scene.h"
#include "sim/simd.h"
#include "tests/bench/bench_scene.h"
#include "tests/bench/bench_timing.h"
#include "tests/bench/path_rays.h"
#include "tests/bench/raw_embree_trace.h"

#include <fmt/format.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::bench {
namespace {

constexpr std::size_t kTerrainTriangles = 96'000;
constexpr std::uint64_t kSeed = 1;

struct Options {
    int reps = 5;
    int warmup = 1;
    bool quick = false;
    std::string only;
    std::string configuration;  // --config: run only configurations whose name contains it
};

Options parse_options(int argc, char** argv) {
    Options o;
    for (int a = 1; a < argc; ++a) {
        const std::string flag = argv[a];
        if (flag == "--quick") {
            o.quick = true;
            o.reps = 1;
            o.warmup = 0;
        } else if (flag == "--config" && a + 1 < argc) {
            o.configuration = argv[++a];
        } else if (!read_timing_flag(argc, argv, a, {o.reps, o.warmup, o.only})) {
            throw sim::UsageError(
                fmt::format("unknown or incomplete option '{}' (use --quick, --reps N, --warmup N, "
                            "--only TEXT, --config TEXT)",
                            flag));
        }
    }
    return o;
}

// A tof_cw block for `model` at `pose`: 80, 16 and 120 MHz, 4 taps, 1 W at 850 nm,
// 10 um pixels behind f/1.2, shot and read noise, ToF fixed patterns.
nlohmann::json tof_block(const sim::CameraModel& model, const sim::Affine3d& pose, int bounces,
                         int spp, bool ground_truth) {
    const sim::Intrinsics& k = model.intrinsics();
    const sim::Distortion& d = model.distortion();
    return {{"name", "tof"},
            {"type", "tof_cw"},
            {"width", model.width()},
            {"height", model.height()},
            {"intrinsics", {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}}},
            {"distortion", sim::distortion_json(d)},
            {"pose", {{"world_from_camera", sim::matrix4_json(pose.matrix())}}},
            {"modulation_hz", {80e6, 16e6, 120e6}},
            {"exposure_s", 5e-4},
            {"emitter", {{"power_w", 2.0}}},
            {"pixel", {{"read_noise_e", 8.0}, {"dark_current_e_s", 50.0}}},
            {"fpn", {{"phase_offset_deg", 0.5}, {"tap_gain_mismatch", 0.005}}},
            {"render", {{"max_bounces", bounces}, {"samples_per_pixel", spp}}},
            {"ground_truth", ground_truth}};
}

struct Variant {
    std::string label;
    std::function<void()> run;
    std::uint64_t rays = 0;  // rays per run (0: not counted)
};

// The taps of a capture, for checking that repeated runs do the same work.
std::vector<std::uint32_t> first_tap(const std::vector<sensors::SensorFrame>& frames) {
    const auto taps = frames.front().frame.uints("tof.f0.tap0");
    return {taps.begin(), taps.end()};
}

struct Configuration {
    std::string name;
    double scale;
    int bounces;
    int spp;
};

// The benchmark scene, lit by the NIR sun or not.
std::unique_ptr<sim::Scene> benchmark_scene(const sim::CameraModel& full, const sim::Affine3d& pose,
                                            bool sun_on, SceneStats& stats) {
    sim::SceneDesc desc =
        make_benchmark_scene(full, pose, kTerrainTriangles, DEPTHSIM_TEST_DATA_DIR "/gltf", stats);
    if (sun_on) {
        // Sunlight in the band (a delta light: one shadow ray per vertex), the ambient the
        // taps' shot noise also carries: 5 W/m^2 in the filter's pass band.
        sim::DirectionalLight sun;
        sun.direction = sim::Vec3d(0.3, -1.0, 0.4).normalized();
        sun.irradiance_w_m2 = sim::make_spectrum(0.0, 0.0, 0.0, 5.0);
        desc.lights.push_back(sun);
    }
    return std::make_unique<sim::Scene>(std::move(desc));
}

// The transient pass of a configuration on its own (what the capture traces first).
struct TransientPass {
    sensors::CwTofConfig config;
    sim::CameraModel camera;
    sim::SceneDesc own_desc;
    std::unique_ptr<sim::Emitters> own;
    std::vector<sensors::CorrelationTarget> targets;

    TransientPass(const nlohmann::json& block, const sim::Affine3d& pose)
        : config(sensors::read_cw_tof_config(sim::Params::root(block, "benchmark"))),
          camera(config.camera.width, config.camera.height, config.camera.intrinsics,
                 config.camera.distortion) {
        own_desc.lights.emplace_back(config.emitter.light(pose));
        own = std::make_unique<sim::Emitters>(own_desc);
        for (double f : config.modulation_hz) {
            for (double p : config.tap_phase_rad) targets.push_back({f, p});
        }
    }
    sim::PathStats run(const sim::Scene& scene, const sim::Affine3d& pose,
                       sim::PacketObserver* observer = nullptr) const {
        const std::size_t pixels = static_cast<std::size_t>(camera.width()) * camera.height();
        sensors::CwCorrelationSink sink(pixels, targets, config.correlation, {});
        sensors::TransientSettings settings = config.render;
        settings.packet_observer = observer;
        return sensors::render_transient(scene, camera, config.lens, config.array, pose, settings,
                                         {kSeed, 0, 0}, *own, sink);
    }
};

// The packets of the direct-light pass on `scene`, recorded on one thread (in tile order).
RawPacketSet record_packets(const TransientPass& pass, const sim::Scene& scene,
                            const sim::Affine3d& pose, bool& mismatch) {
    RawPacketSet set;
    sim::PathStats stats;
    tbb::task_arena(1).execute([&] { stats = pass.run(scene, pose, &set); });
    if (set.closest_rays() != stats.rays || set.shadow_rays() != stats.shadow_rays) {
        std::fprintf(stderr, "recorded %zu + %zu rays of the pass's %llu + %llu\n",
                     set.closest_rays(), set.shadow_rays(),
                     static_cast<unsigned long long>(stats.rays),
                     static_cast<unsigned long long>(stats.shadow_rays));
        mismatch = true;
    }
    return set;
}

void print_timings(const std::vector<Variant>& variants, const std::vector<Timing>& t,
                   int threads) {
    fmt::print("\n{} thread{}\n", threads, threads == 1 ? "" : "s");
    fmt::print("  {:<48} {:>10} {:>10} {:>8} {:>9}\n", "variant", "median ms", "min ms", "fps",
               "Mrays/s");
    for (std::size_t k = 0; k < variants.size(); ++k) {
        fmt::print("  {:<48} {:>10.1f} {:>10.1f} {:>8.1f} {:>9}\n", variants[k].label,
                   t[k].median_ms, t[k].min_ms, 1e3 / t[k].min_ms,
                   variants[k].rays ? fmt::format("{:.2f}", variants[k].rays / (t[k].min_ms * 1e3))
                                    : std::string("-"));
    }
}

// The summary lines: frames per second and the ratios to the raw baselines (minima).
void print_summary(const std::vector<Variant>& variants, const std::vector<Timing>& t) {
    const auto min_of = [&](const std::string& label) -> std::optional<double> {
        for (std::size_t k = 0; k < variants.size(); ++k) {
            if (variants[k].label == label) return t[k].min_ms;
        }
        return std::nullopt;
    };
    double best_raw = 0.0;
    for (std::size_t k = 0; k < variants.size(); ++k) {
        if (variants[k].label.rfind("raw Embree rtc", 0) == 0) {
            best_raw = best_raw == 0.0 ? t[k].min_ms : std::min(best_raw, t[k].min_ms);
        }
    }
    const auto sun = min_of("capture, no ground truth");
    const auto dark = min_of("capture, no ground truth, no sun");
    const auto packets = min_of("raw Embree packets, same rays");
    const auto packets_dark = min_of("raw Embree packets, same rays, no sun");
    if (dark) fmt::print("  => {:.1f} fps without ground truth, without the sun\n", 1e3 / *dark);
    if (sun) {
        fmt::print("  => {:.1f} fps without ground truth, with the sun", 1e3 / *sun);
        if (best_raw > 0.0) {
            fmt::print("; capture / raw Embree single or stream (same ray count) = {:.2f}",
                       *sun / best_raw);
        }
        fmt::print("\n");
    }
    if (sun && packets) {
        fmt::print("  => capture / raw Embree packets (same rays), with the sun = {:.2f}\n",
                   *sun / *packets);
    }
    if (dark && packets_dark) {
        fmt::print("  => capture / raw Embree packets (same rays), without the sun = {:.2f}\n",
                   *dark / *packets_dark);
    }
}

int run(const Options& options) {
    const sim::Affine3d pose = benchmark_pose();
    // One scene for both resolutions: the terrain is laid out for the full camera.
    const sim::CameraModel full = make_left_camera();
    SceneStats stats;
    const std::unique_ptr<sim::Scene> lit = benchmark_scene(full, pose, true, stats);
    const std::unique_ptr<sim::Scene> dark = benchmark_scene(full, pose, false, stats);
    fmt::print(
        "depthsim ToF benchmark: tof_cw, 80 + 16 + 120 MHz x 4 taps, noise on (shot, read, dark, "
        "ToF fixed patterns); OpenCV left sample lens; scene of {} triangles; {}; TBB {} threads; "
        "SIMD {}\n",
        stats.total_triangles(), embree_description(lit->tracer().native_scene()),
        tbb::info::default_concurrency(), sim::to_string(sim::simd_level()));
    fmt::print("timing: {} warm-up + {} timed runs per variant, round-robin; minimum and median\n",
               options.warmup, options.reps);

    const double quick = options.quick ? 0.25 : 1.0;
    const std::vector<Configuration> configurations{
        {"real time: 640x480, direct only, 1 spp", 1.0 * quick, 1, 1},
        {"multipath: 320x240, 2 bounces, 16 spp", 0.5 * quick, 2, 16}};
    bool changed = false, mismatch = false;
    for (const Configuration& c : configurations) {
        if (c.name.find(options.configuration) == std::string::npos) continue;
        const sim::CameraModel model = scaled_left_camera(c.scale);
        fmt::print("\n== {} ({}x{}) ==\n", c.name, model.width(), model.height());
        std::vector<std::unique_ptr<sensors::Sensor>> sensors;
        for (bool gt : {false, true}) {
            sensors.push_back(sensors::make_sensor(
                sim::Params::root(tof_block(model, pose, c.bounces, c.spp, gt), "benchmark")));
        }
        sensors::FrameRequest request;
        request.seed = kSeed;
        const std::vector<std::uint32_t> reference = first_tap(sensors[0]->capture(*lit, request));
        const std::vector<std::uint32_t> reference_dark =
            first_tap(sensors[0]->capture(*dark, request));

        // The transient pass alone, for its ray counts (the capture traces exactly it).
        const TransientPass pass(tof_block(model, pose, c.bounces, c.spp, false), pose);
        const std::size_t pixels = static_cast<std::size_t>(model.width()) * model.height();
        const sim::PathStats path_stats = pass.run(*lit, pose);
        const sim::PathStats dark_stats = pass.run(*dark, pose);
        const std::uint64_t total_rays = path_stats.rays + path_stats.shadow_rays;
        const std::uint64_t dark_rays = dark_stats.rays + dark_stats.shadow_rays;
        fmt::print(
            "transient pass: {} closest-hit + {} shadow rays = {:.2f} per pixel ({:.2f} "
            "without the sun)\n",
            path_stats.rays, path_stats.shadow_rays, double(total_rays) / pixels,
            double(dark_rays) / pixels);

        std::vector<Variant> variants;
        variants.push_back({"capture, no ground truth",
                            [&] {
                                if (first_tap(sensors[0]->capture(*lit, request)) != reference)
                                    changed = true;
                            },
                            total_rays});
        variants.push_back({"capture, no ground truth, no sun",
                            [&] {
                                if (first_tap(sensors[0]->capture(*dark, request)) !=
                                    reference_dark)
                                    changed = true;
                            },
                            dark_rays});
        variants.push_back(
            {"capture with ground truth", [&] { sensors[1]->capture(*lit, request); }, 0});
        variants.push_back({"transient pass only", [&] { pass.run(*lit, pose); }, total_rays});
        RawRaySet raw;
        RawPacketSet packets, packets_dark;
        void* native = lit->tracer().native_scene();
        void* native_dark = dark->tracer().native_scene();
        if (sim::direct_light_only(*lit, pass.config.render.path)) {
            packets = record_packets(pass, *lit, pose, mismatch);
            packets_dark = record_packets(pass, *dark, pose, mismatch);
            variants.push_back({"raw Embree packets, same rays",
                                [&, native] { trace_packets_raw(native, packets); }, total_rays});
            variants.push_back({"raw Embree packets, same rays, no sun",
                                [&, native_dark] { trace_packets_raw(native_dark, packets_dark); },
                                dark_rays});
        }
        PathRayRequest rr;
        rr.samples_per_pixel = c.spp;
        rr.max_bounces = c.bounces;
        rr.light_position = pose.translation();  // the emitter sits at the lens
        rr.closest_rays = path_stats.rays;
        rr.shadow_rays = path_stats.shadow_rays;
        rr.seed = kSeed;
        raw = make_path_rays(*lit, model, pose, rr);
        variants.push_back({"raw Embree rtcIntersect1 + rtcOccluded1",
                            [&, native] {
                                trace_closest_raw(native, raw.closest, RawCall::kSingle);
                                trace_shadow_raw(native, raw.shadow, RawCall::kSingle);
                            },
                            total_rays});
        variants.push_back({"raw Embree rtcIntersect1M + rtcOccluded1M (64)",
                            [&, native] {
                                trace_closest_raw(native, raw.closest, RawCall::kStream64);
                                trace_shadow_raw(native, raw.shadow, RawCall::kStream64);
                            },
                            total_rays});
        if (!options.only.empty()) {
            std::erase_if(variants, [&](const Variant& v) {
                return v.label.find(options.only) == std::string::npos;
            });
        }
        for (int threads : one_and_all_threads()) {
            const std::vector<Timing> t =
                time_variants(variants, threads, options.warmup, options.reps);
            print_timings(variants, t, threads);
            print_summary(variants, t);
        }
    }
    std::fflush(stdout);
    if (changed) {
        std::fprintf(stderr, "depthsim_bench_tof: a repeated capture gave different taps\n");
        return 1;
    }
    if (mismatch) {
        std::fprintf(stderr, "depthsim_bench_tof: the recorded packets are not the pass's rays\n");
        return 1;
    }
    return 0;
}

}  // namespace
}  // namespace depthsim::bench

int main(int argc, char** argv) {
    return depthsim::bench::run_benchmark("depthsim_bench_tof", [&] {
        return depthsim::bench::run(depthsim::bench::parse_options(argc, argv));
    });
}
