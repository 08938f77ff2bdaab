// The tracing clock behind `depthsim render --stats`: per-thread counters summed exactly,
// ticks turned into seconds, and a RayTracer that feeds it only while one is attached.

#include "sim/trace_clock.h"

#include "sim/parallel.h"
#include "sim/scene.h"
#include "sim/scene_desc.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <thread>
#include <vector>

namespace depthsim::sim {
namespace {

TEST(TraceClock, SumsEveryThreadsCountExactly) {
    TraceClock clock;
    // A thousand tasks over every thread TBB has, each adding i ticks.
    constexpr std::uint64_t kTasks = 1000;
    sim::parallel_for(std::uint64_t{0}, kTasks, [&](std::uint64_t i) { clock.add(i); });
    clock.add(1);  // from outside a TBB loop too
    EXPECT_EQ(clock.total_ticks(), kTasks * (kTasks - 1) / 2 + 1);
}

TEST(TraceClock, ScopesCountOnlyWithAClock) {
    TraceClock clock;
    { const TraceClock::Scope none(nullptr); }
    EXPECT_EQ(clock.total_ticks(), 0u);
    {
        const TraceClock::Scope timed(&clock);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    const std::uint64_t ticks = clock.total_ticks();
    EXPECT_GT(ticks, 0u);
    // Seconds from a real clock: only their sanity can be tested.
    const double seconds = clock.seconds(0, ticks);
    EXPECT_GT(seconds, 0.0);
    EXPECT_TRUE(std::isfinite(seconds));
    EXPECT_EQ(clock.seconds(ticks, ticks), 0.0);
    EXPECT_EQ(clock.seconds(ticks, 0), 0.0);
}

// A plane at z = 2 facing the origin.
SceneDesc plane_scene() {
    TriangleMesh mesh;
    mesh.positions = {Vec3f(-10, -10, 2), Vec3f(10, -10, 2), Vec3f(0, 10, 2)};
    mesh.triangles = {{0, 1, 2}};
    Prototype prototype;
    prototype.name = "plane";
    prototype.geometries.push_back(std::move(mesh));
    SceneDesc desc;
    desc.materials.push_back(Material{});
    desc.prototypes.push_back(std::move(prototype));
    desc.instances.push_back(Instance{"plane", 0, Affine3d::Identity()});
    return desc;
}

// The structure-of-arrays packet query on 16 rays down +z; true if the last one hit.
bool trace_coherent_arrays(const Scene& scene) {
    const std::vector<float> x(16, 0.0f), y(16, 0.0f), z(16, 1.0f);
    std::vector<float> t(16), b1(16), b2(16);
    std::vector<std::uint32_t> instance(16), geometry(16), primitive(16);
    scene.tracer().intersect_coherent(Vec3d(0, 0, 0),
                                      CoherentRays{16, x.data(), y.data(), z.data(), nullptr},
                                      CoherentHits{t.data(), b1.data(), b2.data(), instance.data(),
                                                   geometry.data(), primitive.data()});
    return instance[15] != kNoId;
}

// Every query of the tracer once.
void query_every_way(const Scene& scene) {
    const Ray ray{Vec3d(0, 0, 0), Vec3d(0, 0, 1), 0.0, kInf};
    EXPECT_TRUE(scene.tracer().intersect(ray).hit());
    EXPECT_TRUE(scene.tracer().occluded(ray));
    std::vector<Ray> rays(3, ray);
    std::vector<RayHit> hits(3);
    scene.tracer().intersect(rays, hits, true);
    EXPECT_TRUE(hits[2].hit());
    std::vector<Vec3d> directions(17, Vec3d(0, 0, 1));
    std::vector<RayHit> coherent(17);
    scene.tracer().intersect_coherent(Vec3d(0, 0, 0), directions, coherent);
    EXPECT_TRUE(coherent[16].hit());
    EXPECT_TRUE(trace_coherent_arrays(scene));
}

TEST(TraceClock, TheRayTracerFeedsItOnlyWhileAttached) {
    Scene scene(plane_scene());
    TraceClock clock;
    query_every_way(scene);
    EXPECT_EQ(clock.total_ticks(), 0u);

    scene.set_trace_clock(&clock);
    // Each query alone adds time (a query takes far more than one tick).
    const Ray ray{Vec3d(0, 0, 0), Vec3d(0, 0, 1), 0.0, kInf};
    std::uint64_t before = clock.total_ticks();
    (void)scene.tracer().intersect(ray);
    EXPECT_GT(clock.total_ticks(), before);
    before = clock.total_ticks();
    (void)scene.tracer().occluded(ray);
    EXPECT_GT(clock.total_ticks(), before);
    before = clock.total_ticks();
    std::vector<Ray> rays(3, ray);
    std::vector<RayHit> hits(3);
    scene.tracer().intersect(rays, hits, false);
    EXPECT_GT(clock.total_ticks(), before);
    before = clock.total_ticks();
    std::vector<Vec3d> directions(16, Vec3d(0, 0, 1));
    std::vector<RayHit> coherent(16);
    scene.tracer().intersect_coherent(Vec3d(0, 0, 0), directions, coherent);
    EXPECT_GT(clock.total_ticks(), before);
    before = clock.total_ticks();
    EXPECT_TRUE(trace_coherent_arrays(scene));
    EXPECT_GT(clock.total_ticks(), before);

    scene.set_trace_clock(nullptr);
    const std::uint64_t detached = clock.total_ticks();
    query_every_way(scene);
    EXPECT_EQ(clock.total_ticks(), detached);
}

}  // namespace
}  // namespace depthsim::sim
