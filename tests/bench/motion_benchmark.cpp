// Moving-scene benchmark (the moving-scenes issue's): what motion costs on the benchmark
// scene (~100k triangles, 640x480, OpenCV's sample lens, direct light, 4 spp), every figure
// a ratio to a variant of the same run:
//   - a motion-blurred frame (the nine glTF models moving at constant velocity, or by
//     keyframes, samples spread over the exposure through Embree's motion blur) against
//     the still frame at the same samples per pixel;
//   - ground truth with the flow channels (two more poses of the scene, a projection and
//     a visibility ray per pixel and direction) against ground truth without them;
//   - posing the scene at another time (Scene::posed: the top-level BVH over the instances),
//     and with the three Foxes skinned and walking (their mesh deformed, its BVH rebuilt);
//   - a blurred frame with the walking Foxes (17 vertex time steps) against the still one.
// It reports; it never fails on time.
//
//   depthsim_bench_motion [--quick] [--reps N] [--warmup N] [--only TEXT]
//
// The exit status is non-zero only on bad arguments or if a still scene renders other
// bytes through Scene::during than directly.

#include "scenes/gltf_import.h"
#include "sensors/camera/camera_image.h"
#include "sensors/camera/flow_ground_truth.h"
#include "sensors/camera/ground_truth_render.h"
#include "sensors/camera/lens.h"
#include "sim/error.h"
#include "sim/frame.h"
#include "sim/scene.h"
#include "sim/trajectory.h"
#include "tests/bench/bench_scene.h"
#include "tests/bench/bench_timing.h"

#include <fmt/format.h>
#include <tbb/info.h>

#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace depthsim::bench {
namespace {

constexpr std::size_t kTerrainTriangles = 96000;

struct Options {
    bool quick = false;
    int reps = 5;
    int warmup = 1;
    std::string only;
};

Options parse(int argc, char** argv) {
    Options o;
    for (int a = 1; a < argc; ++a) {
        if (std::strcmp(argv[a], "--quick") == 0) {
            o.quick = true;
            o.reps = 1;
        } else if (!read_timing_flag(argc, argv, a, {o.reps, o.warmup, o.only})) {
            throw sim::UsageError(
                fmt::format("unknown or incomplete option '{}' (use --quick, --reps N, --warmup N, "
                            "--only TEXT)",
                            argv[a]));
        }
    }
    return o;
}

// The benchmark scene lit by a point light, with its glTF models moving: at 0.5 m/s and
// 30 deg/s (constant velocity), or through three keyframes.
sim::SceneDesc scene_desc(const sim::CameraModel& model, bool keyframes, bool moving) {
    SceneStats stats;
    sim::SceneDesc desc = make_benchmark_scene(model, benchmark_pose(), kTerrainTriangles,
                                               DEPTHSIM_TEST_DATA_DIR "/gltf", stats);
    desc.lights.push_back(
        sim::PointLight{sim::Vec3d(0, 12, 0), sim::Spectrum::Constant(2000.0), {}});
    if (!moving) return desc;
    for (std::size_t i = kFirstModelInstance; i < desc.instances.size(); ++i) {
        sim::Instance& instance = desc.instances[i];
        const sim::Affine3d rest = instance.world_from_object;
        if (keyframes) {
            sim::KeyframeTrack track;
            track.interpolation = sim::Interpolation::kCubic;
            for (int k = 0; k < 3; ++k) {
                sim::Keyframe key;
                key.time_s = 0.01 * k;
                key.translation_m = rest.translation() + sim::Vec3d(0.005 * k * k, 0, 0.004 * k);
                key.rotation = Eigen::Quaterniond(rest.linear()) *
                               Eigen::AngleAxisd(0.01 * k, sim::Vec3d::UnitY());
                track.keys.push_back(key);
            }
            instance.trajectory = std::make_shared<const sim::Trajectory>(track);
        } else {
            instance.trajectory = std::make_shared<const sim::Trajectory>(
                rest, sim::Motion{sim::Vec3d(0.5, 0, 0.2), sim::Vec3d(0, sim::radians(30.0), 0)});
        }
        instance.world_from_object = instance.trajectory->at(0.0);
    }
    return desc;
}

// The benchmark scene with its Fox prototype skinned and playing "Walk" (the others still).
sim::SceneDesc walking_foxes(const sim::CameraModel& model) {
    sim::SceneDesc desc = scene_desc(model, false, false);
    scenes::GltfOptions options;
    options.animation.name = "Walk";
    sim::SceneDesc fox;
    scenes::import_gltf(DEPTHSIM_TEST_DATA_DIR "/gltf/Fox/glTF/Fox.gltf", options, "Fox", fox);
    int skinned = 0;
    for (sim::Prototype& prototype : desc.prototypes) {
        if (prototype.name.rfind("Fox/", 0) == 0) {
            prototype.skin = fox.prototypes.at(0).skin;
            ++skinned;
        }
    }
    DS_CHECK(skinned == 1, "{} Fox prototypes", skinned);
    return desc;
}

struct Variant {
    std::string label;
    std::function<void()> run;
};

int run(int argc, char** argv) {
    const Options o = parse(argc, argv);
    const sim::CameraModel model = o.quick ? scaled_left_camera(0.25) : make_left_camera();
    const sim::Affine3d pose = benchmark_pose();
    const sim::Scene still(scene_desc(model, false, false));
    const sim::Scene uniform(scene_desc(model, false, true));
    const sim::Scene keyed(scene_desc(model, true, true));
    const sim::Scene walking(walking_foxes(model));
    const sensors::SensorArray array =
        sensors::read_sensor_array(sim::Params::root(nlohmann::json::object(), "bench"));
    const sensors::Lens lens =
        sensors::read_lens(std::nullopt, model.intrinsics().fx * array.pitch_m);
    sensors::ImageSettings settings;
    settings.samples_per_pixel = 4;
    settings.path.max_bounces = 1;
    settings.exposure_s = 0.01;
    const sensors::SampleKey key{3, 0, 0};
    const sensors::Shutter shutter{0.0, settings.exposure_s, {}, pose};

    // A still scene over an exposure is posed at its middle: the same bytes as without.
    {
        const auto a = sensors::render_image(still, model, lens, array, pose, settings, key);
        const auto b = sensors::render_image(*still.during(0.0, 0.01), model, lens, array, pose,
                                             settings, key);
        bool same = a.radiance.size() == b.radiance.size();
        for (std::size_t i = 0; same && i < a.radiance.size(); ++i) {
            same = (a.radiance[i] == b.radiance[i]).all();
        }
        if (!same) {
            fmt::print(stderr,
                       "depthsim_bench_motion: a still scene over an exposure renders "
                       "other bytes\n");
            return 1;
        }
    }
    const auto blurred = [&](const sim::Scene& scene) {
        const auto during = scene.during(0.0, settings.exposure_s);
        sensors::render_image(*during, model, lens, array, pose, settings, key, nullptr, &shutter);
    };
    const auto ground_truth = [&](const sim::Scene& scene, bool flow) {
        sim::Frame frame(model.width(), model.height());
        std::vector<sim::Vec3d> points;
        std::vector<std::uint32_t> instances;
        sensors::GroundTruthOptions options;
        options.points_cam = &points;
        options.instances = &instances;
        sensors::render_ground_truth(scene, model, pose, options, frame);
        if (flow) {
            sensors::add_flow_ground_truth(
                sensors::FlowInputs{scene, model, [&](double) { return pose; }, 0.0, 1.0 / 30.0,
                                    points, instances},
                frame);
        }
    };
    std::vector<Variant> all{
        {"still frame, 4 spp",
         [&] { sensors::render_image(still, model, lens, array, pose, settings, key); }},
        {"blurred, constant velocity (2 steps)", [&] { blurred(uniform); }},
        {"blurred, keyframes (17 steps)", [&] { blurred(keyed); }},
        {"ground truth, moving scene", [&] { ground_truth(uniform, false); }},
        {"ground truth + flow, moving scene", [&] { ground_truth(uniform, true); }},
        {"Scene::posed (top-level BVH)", [&] { (void)uniform.posed(0.005); }},
        {"blurred, skinned Foxes walking (17 steps)", [&] { blurred(walking); }},
        {"Scene::posed, skinned Foxes (BVH rebuilt)", [&] { (void)walking.posed(0.005); }},
    };
    std::vector<Variant> variants;
    for (Variant& v : all) {
        if (v.label.find(o.only) != std::string::npos) variants.push_back(std::move(v));
    }
    fmt::print(
        "depthsim motion benchmark: {}x{}, {} instances ({} moving), direct light, {} spp; "
        "{} warm-up + {} timed runs per variant, round-robin\n",
        model.width(), model.height(), still.desc().instances.size(),
        still.desc().instances.size() - kFirstModelInstance, settings.samples_per_pixel, o.warmup,
        o.reps);
    for (int threads : one_and_all_threads()) {
        const std::vector<Timing> t = time_variants(variants, threads, o.warmup, o.reps);
        fmt::print("\n{} thread{}\n  {:<42} {:>10} {:>10}\n", threads, threads == 1 ? "" : "s",
                   "variant", "median ms", "min ms");
        for (std::size_t k = 0; k < variants.size(); ++k) {
            fmt::print("  {:<42} {:>10.2f} {:>10.2f}\n", variants[k].label, t[k].median_ms,
                       t[k].min_ms);
        }
        if (variants.size() == all.size()) {
            fmt::print("  => blurred / still: {:.2f} (constant velocity), {:.2f} (keyframes)\n",
                       t[1].min_ms / t[0].min_ms, t[2].min_ms / t[0].min_ms);
            fmt::print("  => ground truth with flow / without: {:.2f}\n",
                       t[4].min_ms / t[3].min_ms);
            fmt::print("  => posing the scene / still frame: {:.4f}\n", t[5].min_ms / t[0].min_ms);
            fmt::print("  => blurred with walking Foxes / still: {:.2f}\n",
                       t[6].min_ms / t[0].min_ms);
            fmt::print("  => posing with skinned Foxes / still frame: {:.4f} ({:.2f} ms)\n",
                       t[7].min_ms / t[0].min_ms, t[7].min_ms);
        }
    }
    return 0;
}

}  // namespace
}  // namespace depthsim::bench

int main(int argc, char** argv) {
    return depthsim::bench::run_benchmark("depthsim_bench_motion",
                                          [&] { return depthsim::bench::run(argc, argv); });
}
