// Rendering benchmark (the foundation issue's): depthsim's render_ground_truth
// producing depth + ground truth (all twelve channels) for a 640x480 camera (OpenCV's
// calibrated sample lens) on a scene of ~100k triangles, against baseline loops in the
// same process that trace the identical rays with raw Embree calls and do nothing
// else. depthsim is timed twice: into a new frame each time (as a sensor's capture()
// does, so the planes are allocated and first touched every frame) and into a frame
// reused from the previous render (as the raw loops reuse their t buffer). Reports
// median and minimum ms per frame, Mrays/s and the ratio depthsim / best raw baseline
// (target: within 1.2x), for 1 thread and all threads; and, beside, the render of Z and
// range only. It reports; it never fails on time.
//
//   depthsim_bench_render [--quick] [--reps N] [--warmup N] [--only TEXT]
//
//   --quick     1 repetition after 1 warm-up run (a CTest smoke run)
//   --reps N    timed repetitions of every variant (default 20)
//   --warmup N  untimed runs of every variant first (default 3)
//   --only TEXT time only variants whose label contains TEXT (for profiling)
//
// Variants are timed round-robin (one run of each, repeated), so a burst of load
// from another process on the machine hits all of them alike; the minimum is the
// least disturbed estimate. The exit status is non-zero only if the rendered
// ground truth disagrees with the raw Embree hits (then the timings compare
// different work), a reused frame renders other bytes than a new one, or on bad
// arguments.

#include "sensors/camera/ground_truth_render.h"
#include "sim/error.h"
#include "sim/frame.h"
#include "sim/scene.h"
#include "tests/bench/bench_scene.h"
#include "tests/bench/bench_timing.h"
#include "tests/bench/raw_embree_trace.h"

#include <fmt/format.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace depthsim::bench {
namespace {

// ~96k terrain triangles + ~3.8k in the glTF instances + 2 ground = ~100k.
constexpr std::size_t kTerrainTriangles = 96'000;

struct Options {
    int reps = 20;
    int warmup = 3;
    std::string only;
};

Options parse_options(int argc, char** argv) {
    Options options;
    for (int a = 1; a < argc; ++a) {
        const std::string flag = argv[a];
        if (flag == "--quick") {
            options.reps = 1;
            options.warmup = 1;
        } else if (!read_timing_flag(argc, argv, a, {options.reps, options.warmup, options.only})) {
            throw sim::UsageError(
                fmt::format("unknown or incomplete option '{}' (use --quick, --reps N, --warmup N, "
                            "--only TEXT)",
                            flag));
        }
    }
    return options;
}

// kDepthsim: a new frame per render, as a sensor's capture() makes one; kReused: the
// same frame rendered again (its planes overwritten in place, as the raw loops reuse
// their t buffer); kDepthOnly: a new frame with only Z and range (a camera's
// "ground_truth_channels": ["Z", "range"]); kTrace: no channels asked for, so it only
// traces (the breakdown).
enum class Kind { kDepthsim, kReused, kDepthOnly, kRaw, kTrace };

struct Variant {
    std::string label;
    Kind kind;
    std::function<void()> run;
};

void print_table(const std::vector<Variant>& variants, const std::vector<Timing>& timings,
                 int threads, std::size_t rays) {
    const auto find = [&](Kind kind, bool best) {
        int found = -1;
        for (std::size_t k = 0; k < variants.size(); ++k) {
            if (variants[k].kind != kind) continue;
            if (found < 0 || (best && timings[k].min_ms < timings[found].min_ms)) {
                found = static_cast<int>(k);
            }
        }
        return found;
    };
    const int depthsim = find(Kind::kDepthsim, false);
    const int best_raw = find(Kind::kRaw, true);
    fmt::print("\n{} thread{}\n", threads, threads == 1 ? "" : "s");
    fmt::print("  {:<52} {:>10} {:>9} {:>9} {:>10}\n", "variant", "median ms", "min ms", "Mrays/s",
               "depthsim/x");
    for (std::size_t k = 0; k < variants.size(); ++k) {
        const Timing& t = timings[k];
        const std::string ratio =
            depthsim >= 0 ? fmt::format("{:.2f}", timings[depthsim].min_ms / t.min_ms) : "-";
        fmt::print("  {:<52} {:>10.2f} {:>9.2f} {:>9.2f} {:>10}\n", variants[k].label, t.median_ms,
                   t.min_ms, rays / (t.min_ms * 1e3), ratio);
    }
    if (depthsim < 0 || best_raw < 0) return;
    const double ds = timings[depthsim].min_ms;
    const double raw = timings[best_raw].min_ms;
    fmt::print("  => depthsim / best raw ({}): {:.2f} (min), {:.2f} (median); target <= 1.20\n",
               variants[best_raw].label, ds / raw,
               timings[depthsim].median_ms / timings[best_raw].median_ms);
    const int depth_only = find(Kind::kDepthOnly, false);
    if (depth_only >= 0) {
        fmt::print("  => depthsim, Z and range only / best raw: {:.2f} (min), {:.2f} (median)\n",
                   timings[depth_only].min_ms / raw,
                   timings[depth_only].median_ms / timings[best_raw].median_ms);
    }
    const int reused = find(Kind::kReused, false);
    const int trace = find(Kind::kTrace, false);
    if (reused < 0 || trace < 0) return;
    const double re = timings[reused].min_ms;
    fmt::print("  => depthsim into a reused frame / best raw: {:.2f} (min), {:.2f} (median)\n",
               re / raw, timings[reused].median_ms / timings[best_raw].median_ms);
    // Differences of minima telescope to depthsim - best raw; each is one step's cost.
    const double tr = timings[trace].min_ms;
    fmt::print(
        "  => depthsim - best raw = {:.2f} ms: tracing through RayTracer {:+.2f}, ground truth "
        "(double-precision completion, normals, uv, channel writes) {:+.2f}, allocating the "
        "new frame's 12 planes {:+.2f}\n",
        ds - raw, tr - raw, re - tr, ds - re);
}

struct Agreement {
    std::size_t pixels = 0;
    std::size_t hits = 0;
    std::size_t terrain_hits = 0;
    std::size_t model_hits = 0;
    std::size_t hit_mismatches = 0;       // surface in one, none in the other
    std::size_t instance_mismatches = 0;  // both hit, different instance
    std::size_t z_mismatches = 0;         // both hit, Z beyond the tolerance
    double max_z_rel = 0.0;
    std::size_t raw_t_differences = 0;  // other raw methods vs rtcIntersect8, bitwise
    std::size_t reuse_differences = 0;  // a frame rendered twice vs a new one, bitwise
};

// Embree's float t carries a few ulps (1.2e-7 each) of rounding, more at grazing
// incidence; depthsim's Z is refined in double from the same triangle (sim/scene.cpp).
// 1e-5 relative, i.e. 84 float ulps, is float agreement; a ray that hit a different
// surface shows far above it.
constexpr double kZRelTolerance = 1e-5;

Agreement compare(const sim::Frame& frame, const sim::CameraModel& model, std::span<const float> t,
                  std::span<const std::uint32_t> instance) {
    Agreement a;
    const auto z = frame.floats("Z");
    const auto ids = frame.uints("instance");
    for (std::size_t p = 0; p < model.pixel_rays().size(); ++p) {
        const sim::Vec3d& d_cam = model.pixel_rays()[p];
        if (!d_cam.allFinite()) continue;
        ++a.pixels;
        const bool raw_hit = instance[p] != sim::kNoId;
        if (raw_hit != std::isfinite(z[p])) {
            ++a.hit_mismatches;
            continue;
        }
        if (!raw_hit) continue;
        ++a.hits;
        if (instance[p] == 0) ++a.terrain_hits;
        if (instance[p] >= kFirstModelInstance) ++a.model_hits;
        if (ids[p] != instance[p] + 1) ++a.instance_mismatches;
        const double z_raw = static_cast<double>(t[p]) * d_cam.z();
        const double rel = std::fabs(z[p] - z_raw) / std::fabs(z_raw);
        a.max_z_rel = std::max(a.max_z_rel, rel);
        if (!(rel <= kZRelTolerance)) ++a.z_mismatches;
    }
    return a;
}

// Channels of `b` whose bytes differ from `a`'s of the same name (or are missing).
std::size_t frame_differences(const sim::Frame& a, const sim::Frame& b) {
    std::size_t differences = a.channels().size() == b.channels().size() ? 0 : 1;
    for (const sim::Channel& c : a.channels()) {
        const sim::Channel* other = b.find(c.name);
        if (other == nullptr || other->data != c.data) {
            // Compare bytes, not values: NaN planes must compare equal to themselves.
            const bool same =
                other != nullptr &&
                std::visit(
                    [&](const auto& x) {
                        using V = std::decay_t<decltype(x)>;
                        const auto* y = std::get_if<V>(&other->data);
                        return y != nullptr && y->size() == x.size() &&
                               std::memcmp(x.data(), y->data(), x.size() * sizeof(x[0])) == 0;
                    },
                    c.data);
            if (!same) ++differences;
        }
    }
    return differences;
}

// depthsim's frame and every raw method's hits, compared pixel by pixel.
Agreement check_identical_work(const sim::Scene& scene, const sim::CameraModel& model,
                               const sim::Affine3d& pose, const FloatRays& rays) {
    sim::Frame frame(model.width(), model.height());
    sensors::GroundTruthOptions options;
    sensors::render_ground_truth(scene, model, pose, options, frame);
    const std::size_t n = model.pixel_rays().size();
    std::vector<float> t(n, sim::kInfF);
    std::vector<std::uint32_t> instance(n, sim::kNoId);
    trace_raw(scene.tracer().native_scene(), rays, RawMethod::kPacket8, t, instance);
    Agreement a = compare(frame, model, t, instance);
    // Rendering into a frame that already holds the planes overwrites every pixel.
    sim::Frame again(model.width(), model.height());
    for (int k = 0; k < 2; ++k) sensors::render_ground_truth(scene, model, pose, options, again);
    a.reuse_differences = frame_differences(frame, again);
    for (RawMethod m :
         {RawMethod::kPacket16, RawMethod::kStream, RawMethod::kStreamBlocks, RawMethod::kSingle}) {
        std::vector<float> other(n, sim::kInfF);
        trace_raw(scene.tracer().native_scene(), rays, m, other);
        for (std::size_t p = 0; p < n; ++p) {
            if (rays.valid[p] && other[p] != t[p]) ++a.raw_t_differences;
        }
    }
    return a;
}

void print_agreement(const Agreement& a) {
    fmt::print(
        "\nidentical work: {} rays, {} hits ({:.2f}%): {} terrain, {} glTF models, {} "
        "ground plane\n",
        a.pixels, a.hits, 100.0 * a.hits / std::max<std::size_t>(1, a.pixels), a.terrain_hits,
        a.model_hits, a.hits - a.terrain_hits - a.model_hits);
    fmt::print("  hit/miss mismatches depthsim vs raw rtcIntersect8: {}\n", a.hit_mismatches);
    fmt::print("  instance mismatches: {}\n", a.instance_mismatches);
    fmt::print("  Z vs raw t * dir.z beyond {:.0e} relative: {} (max {:.2e})\n", kZRelTolerance,
               a.z_mismatches, a.max_z_rel);
    fmt::print("  raw t differing between Embree call types (bitwise): {}\n", a.raw_t_differences);
    fmt::print("  channels differing between a new and a reused frame (bitwise): {}\n",
               a.reuse_differences);
}

std::vector<Variant> make_variants(const sim::Scene& scene, const sim::CameraModel& model,
                                   const sim::Affine3d& pose, const FloatRays& rays,
                                   std::vector<float>& t_sink, sim::Frame& reused) {
    std::vector<Variant> variants;
    variants.push_back({"depthsim render_ground_truth, new frame each time", Kind::kDepthsim, [&] {
                            sim::Frame frame(model.width(), model.height());
                            sensors::GroundTruthOptions options;
                            sensors::render_ground_truth(scene, model, pose, options, frame);
                        }});
    variants.push_back({"depthsim render_ground_truth, frame reused", Kind::kReused, [&] {
                            sensors::GroundTruthOptions options;
                            sensors::render_ground_truth(scene, model, pose, options, reused);
                        }});
    variants.push_back({"depthsim, Z and range only, new frame each time", Kind::kDepthOnly, [&] {
                            sim::Frame frame(model.width(), model.height());
                            sensors::GroundTruthOptions options;
                            options.which = sensors::GroundTruthChannels::none();
                            options.which.add(sensors::GroundTruthChannel::kZ);
                            options.which.add(sensors::GroundTruthChannel::kRange);
                            sensors::render_ground_truth(scene, model, pose, options, frame);
                        }});
    for (RawMethod m : {RawMethod::kPacket8, RawMethod::kPacket16, RawMethod::kStream,
                        RawMethod::kStreamBlocks, RawMethod::kSingle}) {
        variants.push_back({std::string(raw_method_name(m)), Kind::kRaw,
                            [&, m] { trace_raw(scene.tracer().native_scene(), rays, m, t_sink); }});
    }
    variants.push_back({"  step: tracing only (no channels)", Kind::kTrace, [&] {
                            sim::Frame frame(model.width(), model.height());
                            sensors::GroundTruthOptions options;
                            options.channels = false;
                            sensors::render_ground_truth(scene, model, pose, options, frame);
                        }});
    return variants;
}

int run(const Options& options) {
    const sim::CameraModel model = make_left_camera();
    const sim::Affine3d pose = benchmark_pose();
    SceneStats stats;
    const auto build_start = std::chrono::steady_clock::now();
    const sim::Scene scene(make_benchmark_scene(model, pose, kTerrainTriangles,
                                                DEPTHSIM_TEST_DATA_DIR "/gltf", stats));
    const double build_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();
    const FloatRays rays = make_float_rays(model, pose);

    fmt::print("depthsim render benchmark: {}x{} camera (OpenCV left sample lens), {} rays/frame\n",
               model.width(), model.height(), rays.valid_count);
    fmt::print(
        "scene: {} triangles = {} terrain ({} in view) + {} in {} glTF instances + 2 "
        "ground ({} stored once per prototype); built in {:.2f} s\n",
        stats.total_triangles(), stats.terrain_triangles, stats.terrain_triangles_in_view,
        stats.model_triangles, stats.model_instances, stats.unique_triangles, build_s);
    fmt::print("{}; TBB {} threads by default\n", embree_description(scene.tracer().native_scene()),
               tbb::info::default_concurrency());
    fmt::print("render_ground_truth and the raw baselines: 16x16 tiles, 4x4-block ray order\n");
    fmt::print("timing: {} warm-up + {} timed runs per variant, round-robin\n", options.warmup,
               options.reps);

    const Agreement agreement = check_identical_work(scene, model, pose, rays);
    print_agreement(agreement);

    std::vector<float> t_sink(model.pixel_rays().size(), sim::kInfF);
    sim::Frame reused(model.width(), model.height());
    std::vector<Variant> variants = make_variants(scene, model, pose, rays, t_sink, reused);
    if (!options.only.empty()) {
        std::erase_if(variants, [&](const Variant& v) {
            return v.label.find(options.only) == std::string::npos;
        });
    }
    for (int threads : one_and_all_threads()) {
        print_table(variants, time_variants(variants, threads, options.warmup, options.reps),
                    threads, rays.valid_count);
    }
    std::fflush(stdout);
    const bool identical = agreement.hit_mismatches == 0 && agreement.instance_mismatches == 0 &&
                           agreement.z_mismatches == 0 && agreement.raw_t_differences == 0 &&
                           agreement.reuse_differences == 0;
    return identical ? 0 : 1;
}

}  // namespace
}  // namespace depthsim::bench

int main(int argc, char** argv) {
    return depthsim::bench::run_benchmark("depthsim_bench_render", [&] {
        return depthsim::bench::run(depthsim::bench::parse_options(argc, argv));
    });
}
