// Scene::ground_truth_hits: Embree's float hits of a camera tile completed in double
// precision, as Scene::surface does with SurfaceDetail::kGroundTruth. Rays are taken in
// runs that hit the same triangle mesh of the same instance: the per-instance work is
// done once per run, and the run is completed by the SIMD kernel of
// sim/ground_truth_kernel.h, compiled here once per level (sim/simd.h). Rays that hit a
// sphere are completed one at a time by Scene::surface.

#include "sim/error.h"
#include "sim/scene.h"
#include "sim/simd.h"
#include "sim/simd_lanes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace depthsim::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// v / |v|; not finite where v is zero or not finite.
inline Vec3d unit(const Vec3d& v) { return v * (1.0 / std::sqrt(v.squaredNorm())); }

// The kernel's bound on a mesh: its indices and gathers are 32-bit, and the largest
// index it forms is 3 * (vertex or triangle count) + 2. Larger meshes (beyond 17 GB of
// indices) are completed one ray at a time by Scene::surface.
constexpr std::size_t kMaxKernelElements = (std::numeric_limits<std::uint32_t>::max() - 2) / 3;

// Rays completed by one kernel call, so that its face-normal scratch stays small.
constexpr std::size_t kChunk = 256;

// A 3x3 matrix, row-major.
struct RowMajor3 {
    double m[9] = {};
};

RowMajor3 row_major(const Mat3d& m) {
    RowMajor3 out;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) out.m[3 * r + c] = m(r, c);
    }
    return out;
}

// What a run of rays that hit one triangle mesh of one instance shares.
struct MeshRun {
    const std::uint32_t* triangles = nullptr;  // 3 vertex indices per triangle
    const float* positions = nullptr;          // xyz per vertex, object frame
    const float* normals = nullptr;            // xyz per vertex; nullptr: none
    const float* texcoords = nullptr;          // uv per vertex (TEXCOORD_0); nullptr: none
    double origin[3] = {};                     // the rays' origin, object frame
    RowMajor3 object_from_world;               // linear part
    RowMajor3 frame_normal_from_object;        // frame_from_world * (M^-T of the instance)
    std::uint32_t instance = kNoId;
    std::uint32_t material = kNoId;
};

// The arrays of one kernel call, offset to its first ray: Embree's hits and the
// world-frame directions in; the completed hits (normals and texture coordinates null
// when not asked for), and the face normals (output frame) for fall_back, out.
struct RunArrays {
    const std::uint32_t* primitive;
    const float* hit_t;
    const float* hit_b1;
    const float* hit_b2;
    const double* dir_x;
    const double* dir_y;
    const double* dir_z;
    double* t;
    double* normal_x;
    double* normal_y;
    double* normal_z;
    double* u;
    double* v;
    double* face_x;
    double* face_y;
    double* face_z;
};

// The kernel, once per level: 128-bit vectors on the x86-64 baseline, 256 and 512 bits
// on the AVX2 and AVX-512 levels.
#define DEPTHSIM_LANES_PART "sim/ground_truth_kernel.h"
#include "sim/simd_lanes_levels.h"

using RunKernel = bool (*)(const MeshRun&, const RunArrays&, std::size_t);

RunKernel run_kernel(SimdLevel level) {
    require_simd_level(level);
    switch (level) {
        case SimdLevel::kAvx512:
            return &avx512::complete_run;
        case SimdLevel::kAvx2:
            return &avx2::complete_run;
        case SimdLevel::kScalar:
            break;
    }
    return &sse2::complete_run;
}

// The shading normals the kernel left not finite: where vertex normals cancel, the face
// normal; where the triangle is degenerate and has none either, the direction back to
// the origin.
void fall_back(const RunArrays& a, std::size_t n, const Mat3d& frame_from_world) {
    for (std::size_t k = 0; k < n; ++k) {
        Vec3d normal(a.normal_x[k], a.normal_y[k], a.normal_z[k]);
        if (normal.allFinite()) continue;
        normal = unit(Vec3d(a.face_x[k], a.face_y[k], a.face_z[k]));
        if (!normal.allFinite()) {
            normal = unit(-(frame_from_world * Vec3d(a.dir_x[k], a.dir_y[k], a.dir_z[k])));
        }
        a.normal_x[k] = normal.x();
        a.normal_y[k] = normal.y();
        a.normal_z[k] = normal.z();
    }
}

// Rays [b, e) of the batch, all of which hit the same geometry of the same instance.
struct RunRange {
    std::size_t b = 0;
    std::size_t e = 0;
};

// Completes the rays of a triangle-mesh run with the kernel, kChunk at a time.
void complete_mesh_run(RunKernel kernel, const MeshRun& run, const GroundTruthRays& rays,
                       const Mat3d& frame_from_world, const GroundTruthHits& out, RunRange r) {
    alignas(64) double face[3][kChunk];
    const CoherentHits& h = rays.hits;
    for (std::size_t b = r.b; b < r.e; b += kChunk) {
        const std::size_t n = std::min(kChunk, r.e - b);
        const auto at = [b](double* p) { return p == nullptr ? nullptr : p + b; };
        const RunArrays a{h.primitive + b,  h.t + b,          h.b1 + b,         h.b2 + b,
                          rays.dir_x + b,   rays.dir_y + b,   rays.dir_z + b,   out.t + b,
                          at(out.normal_x), at(out.normal_y), at(out.normal_z), at(out.u),
                          at(out.v),        face[0],          face[1],          face[2]};
        if (kernel(run, a, n)) fall_back(a, n, frame_from_world);
        std::fill_n(out.instance + b, n, run.instance);
        std::fill_n(out.material + b, n, run.material);
    }
}

void set_miss(const GroundTruthHits& out, std::size_t k) {
    out.t[k] = kInf;
    if (out.normal_x != nullptr) out.normal_x[k] = out.normal_y[k] = out.normal_z[k] = kNaN;
    if (out.u != nullptr) out.u[k] = out.v[k] = kNaN;
    out.instance[k] = kNoId;
    out.material[k] = kNoId;
}

// The run that starts at ray k (a hit): up to the next ray with other ids.
RunRange run_at(const CoherentHits& hits, std::size_t count, std::size_t k) {
    std::size_t e = k + 1;
    while (e < count && hits.instance[e] == hits.instance[k] &&
           hits.geometry[e] == hits.geometry[k]) {
        ++e;
    }
    return {k, e};
}

// The kernel reads the mesh's arrays as flat float and index arrays.
static_assert(sizeof(Vec3f) == 3 * sizeof(float) && sizeof(Vec2f) == 2 * sizeof(float));
static_assert(sizeof(std::array<std::uint32_t, 3>) == 3 * sizeof(std::uint32_t));

bool kernel_can_take(const TriangleMesh& mesh) {
    return mesh.triangles.size() <= kMaxKernelElements &&
           mesh.positions.size() <= kMaxKernelElements;
}

}  // namespace

void Scene::ground_truth_hits(const Vec3d& origin, const GroundTruthRays& rays,
                              const Mat3d& frame_from_world, const GroundTruthHits& out,
                              SimdLevel level) const {
    const RunKernel kernel = run_kernel(level);
    // What the previous run's instance and geometry give every ray: neighbouring pixels
    // mostly hit the same mesh, so the lookups and the per-instance products are done
    // once per run of equal ids, not per ray.
    std::uint32_t instance = kNoId;
    std::uint32_t geometry = kNoId;
    const TriangleMesh* mesh = nullptr;  // nullptr: completed by surface(), one by one
    MeshRun run;
    const CoherentHits& hits = rays.hits;
    for (std::size_t k = 0; k < rays.count;) {
        if (hits.instance[k] == kNoId) {
            set_miss(out, k++);
            continue;
        }
        const RunRange r = run_at(hits, rays.count, k);
        k = r.e;
        if (hits.instance[r.b] != instance) {
            instance = hits.instance[r.b];
            DS_CHECK(instance < m_desc.instances.size(), "instance {}", instance);
            geometry = kNoId;
            const InstanceFrames& frames = m_frames[instance];
            const Vec3d origin_object = frames.object_from_world * origin;
            for (int c = 0; c < 3; ++c) run.origin[c] = origin_object[c];
            run.object_from_world = row_major(frames.object_from_world.linear());
            run.frame_normal_from_object =
                row_major(frame_from_world * frames.world_normal_from_object);
            run.instance = instance;
        }
        if (hits.geometry[r.b] != geometry) {
            const Prototype& prototype = *m_prototypes[m_desc.instances[instance].prototype];
            geometry = hits.geometry[r.b];
            DS_CHECK(geometry < prototype.geometries.size(), "geometry {}", geometry);
            mesh = std::get_if<TriangleMesh>(&prototype.geometries[geometry]);
            if (mesh != nullptr && !kernel_can_take(*mesh)) mesh = nullptr;
            if (mesh != nullptr) {
                run.triangles = mesh->triangles.data()->data();
                run.positions = mesh->positions.data()->data();
                run.normals = mesh->normals.empty() ? nullptr : mesh->normals.data()->data();
                run.texcoords =
                    mesh->texcoords[0].empty() ? nullptr : mesh->texcoords[0].data()->data();
                run.material = mesh->material;
            }
        }
        if (mesh != nullptr) {
            complete_mesh_run(kernel, run, rays, frame_from_world, out, r);
            continue;
        }
        for (std::size_t j = r.b; j < r.e; ++j) {
            const Vec3d direction(rays.dir_x[j], rays.dir_y[j], rays.dir_z[j]);
            const RayHit hit{hits.t[j],        hits.b1[j],       hits.b2[j],
                             hits.instance[j], hits.geometry[j], hits.primitive[j]};
            const SurfaceHit s = surface(Ray{origin, direction}, hit, SurfaceDetail::kGroundTruth);
            out.t[j] = s.t;
            if (out.normal_x != nullptr) {
                const Vec3d n = unit(frame_from_world * s.shading_normal);
                out.normal_x[j] = n.x();
                out.normal_y[j] = n.y();
                out.normal_z[j] = n.z();
            }
            if (out.u != nullptr) {
                out.u[j] = s.texcoords[0].x();
                out.v[j] = s.texcoords[0].y();
            }
            out.instance[j] = s.instance;
            out.material[j] = s.material;
        }
    }
}

}  // namespace depthsim::sim
