#pragma once
// The immutable, ray-traceable scene: the scene description plus its BVH, and the
// double-precision completion of Embree's float hits. Built once; every const
// method is thread-safe.

#include "sim/emitters.h"
#include "sim/math.h"
#include "sim/ray_tracer.h"
#include "sim/scene_desc.h"
#include "sim/simd.h"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace depthsim::sim {

/// A completed ray-surface intersection in the world frame.
struct SurfaceHit {
    double t = kInf;                   // ray parameter (distance if the direction is unit)
    Vec3d position{0.0, 0.0, 0.0};     // exactly origin + t * direction
    Vec3d geometric_normal{0, 0, 1};   // unit, facing the ray's origin
    Vec3d shading_normal{0, 0, 1};     // unit interpolated vertex normal, same side
    std::array<Vec2d, 2> texcoords{};  // TEXCOORD_0/1; NaN where the mesh has none
    Vec4d vertex_color{1.0, 1.0, 1.0, 1.0};
    Vec2d barycentric{0.0, 0.0};     // weights of vertices 1 and 2 (triangles)
    double time_s = 0.0;             // the ray's scene time
    std::uint32_t instance = kNoId;  // index into SceneDesc::instances
    std::uint32_t geometry = kNoId;  // index into the prototype's geometries
    std::uint32_t primitive = kNoId;
    std::uint32_t material = kNoId;  // index into SceneDesc::materials
};

/// A material evaluated at a surface point (factors times textures).
struct SurfaceMaterial {
    BsdfParams bsdf;                       // base colour per band (R, G, B, NIR) included
    double alpha = 1.0;                    // base colour alpha (coverage; not used yet)
    Spectrum emission = Spectrum::Zero();  // emitted radiance, W/(m^2 sr) per band
};

/// Rays from one origin and Embree's hits for them (a camera tile), structure of
/// arrays, `count` long: the input of Scene::ground_truth_hits.
struct GroundTruthRays {
    std::size_t count = 0;
    const double* dir_x = nullptr;  // world frame, as traced (need not be unit)
    const double* dir_y = nullptr;
    const double* dir_z = nullptr;
    CoherentHits hits;  // read only
};

/// The part of a SurfaceHit that ground truth uses (SurfaceDetail::kGroundTruth), with
/// the shading normal in a frame of the caller's choice; structure of arrays, each
/// GroundTruthRays::count long. The normal's or the texture coordinates' arrays may be
/// null: then they are not computed. Where a ray hit nothing: t = +inf, instance and
/// material kNoId, normal and texture coordinates NaN.
struct GroundTruthHits {
    double* t = nullptr;         // ray parameter (distance if the direction is unit)
    double* normal_x = nullptr;  // unit shading normal, facing the ray's origin
    double* normal_y = nullptr;
    double* normal_z = nullptr;
    double* u = nullptr;  // TEXCOORD_0; NaN where the mesh has none
    double* v = nullptr;
    std::uint32_t* instance = nullptr;
    std::uint32_t* material = nullptr;
};

/// How much of a SurfaceHit Scene::surface fills in.
enum class SurfaceDetail {
    kFull,         // everything
    kGroundTruth,  // t, position, shading_normal, texcoords[0], ids, material; the
                   // geometric normal is only used to orient the shading normal
};

class Scene {
  public:
    /// Validates references in `desc` and builds the BVH, at scene time 0. Throws
    /// InternalError for dangling indices (scenes/ must not produce them) and IoError
    /// from Embree.
    explicit Scene(SceneDesc desc);
    ~Scene();
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    /// The description; its instances' world_from_object are their transforms at time 0
    /// (world_from_object(i) gives them at this scene's time).
    const SceneDesc& desc() const { return m_desc; }

    /// This scene at scene time `time_s`: every moving instance placed where its
    /// trajectory puts it then, emissive triangles included, and every skinned prototype
    /// deformed to then (sim/skin.h; its BVH rebuilt). Other geometry, textures and the
    /// prototype BVHs are shared, not copied; only the top-level BVH over the instances
    /// is built (microseconds for a few instances). Thread-safe.
    std::unique_ptr<Scene> posed(double time_s) const;
    /// This scene over the scene-time interval [t0, t1] (an exposure): each ray is traced
    /// at its own Ray::time_s, moving instances where their trajectories put them then
    /// (Embree motion blur: time steps on their instances, exact for constant velocity;
    /// keyframed motion followed at 17 steps), and hits are completed with the instance's
    /// exact transform at the ray's time. Skinned prototypes carry 17 poses across the
    /// interval as time steps of their vertices, interpolated linearly at the ray's time by
    /// Embree and by the hit's completion alike. time_s() is the interval's middle, where
    /// world_from_object(), prototype() and the emitters (emissive triangles) are placed. A
    /// still scene, or an empty interval, gives posed() at the middle.
    std::unique_ptr<Scene> during(double t0, double t1) const;
    /// The scene time this scene shows (0 unless made by posed() or during()).
    double time_s() const { return m_time_s; }
    /// True if any instance has a trajectory that moves or any prototype deforms.
    bool moving() const { return m_moving; }
    /// True if instance `instance`'s prototype deforms (a skinned mesh whose joints move):
    /// its surface points move in its object frame.
    bool deforms(std::uint32_t instance) const {
        return m_deforms[m_desc.instances[instance].prototype];
    }
    /// Prototype `index` at this scene's time: a skinned one posed, others as described.
    const Prototype& prototype(std::uint32_t index) const { return *m_prototypes[index]; }
    /// The world position at this scene's time of the point with barycentrics (b1, b2) on
    /// triangle `primitive` of geometry `geometry` of instance `instance` (a point that moves
    /// with a deforming surface); for a sphere, the point (b1, b2) is not defined: nullopt.
    std::optional<Vec3d> point_on(std::uint32_t instance, std::uint32_t geometry,
                                  std::uint32_t primitive, double b1, double b2) const;
    /// Instance `instance`'s transform at this scene's time.
    const Affine3d& world_from_object(std::uint32_t instance) const {
        return m_frames[instance].world_from_object;
    }
    const Affine3d& object_from_world(std::uint32_t instance) const {
        return m_frames[instance].object_from_world;
    }
    const RayTracer& tracer() const { return *m_tracer; }
    /// Times the tracer's queries into `clock` (RayTracer::set_trace_clock); null stops it.
    void set_trace_clock(TraceClock* clock) { m_tracer->set_trace_clock(clock); }
    const Emitters& emitters() const { return *m_emitters; }

    /// Completes a hit reported by tracer() for `ray`: recomputes the distance in
    /// double precision from the exact primitive, interpolates attributes.
    SurfaceHit surface(const Ray& ray, const RayHit& hit,
                       SurfaceDetail detail = SurfaceDetail::kFull) const;
    /// Completes a batch of hits reported by tracer() for rays from one `origin`, as
    /// surface() with kGroundTruth does, with the shading normal mapped by the rotation
    /// `frame_from_world` (e.g. camera_from_world) and renormalized. Per-instance work
    /// is done once per run of rays with equal ids; triangle runs are completed by the
    /// SIMD kernels of `level`, which all give the same bits (sim/ground_truth_hits.cpp).
    void ground_truth_hits(const Vec3d& origin, const GroundTruthRays& rays,
                           const Mat3d& frame_from_world, const GroundTruthHits& out,
                           SimdLevel level) const;
    /// Closest surface along `ray`, if any.
    std::optional<SurfaceHit> intersect(const Ray& ray) const;
    bool occluded(const Ray& ray) const { return m_tracer->occluded(ray); }

    /// Evaluates the hit's material and textures.
    SurfaceMaterial material_at(const SurfaceHit& hit) const;
    /// The point where a procedural texture in `space` is evaluated for `hit`:
    /// (u, v, 0) of TEXCOORD_0, or the hit position in its instance's object frame
    /// or in the world (m). Needs hit.instance for the object frame.
    Vec3d texture_point(const SurfaceHit& hit, TextureSpace space) const;

  private:
    Scene(const Scene& base, double time_s);
    Scene(const Scene& base, double t0, double t1, int steps);
    void set_frames(std::span<const Affine3d> world_from_object);
    // Poses the deforming prototypes at `times` (one: m_prototypes; several: m_steps too);
    // returns what the tracer replaces.
    std::vector<PosedPrototype> pose_prototypes(std::span<const double> times);

    struct InstanceFrames {
        Affine3d world_from_object;
        Affine3d object_from_world;
        Mat3d world_normal_from_object;  // inverse transpose of the linear part
    };
    InstanceFrames frames_at(const Instance& instance, double time_s) const;
    // `later` (with weight `blend`): the next time step of a deforming mesh, whose vertices
    // are interpolated linearly with `mesh`'s as Embree does.
    SurfaceHit triangle_surface(const Ray& ray, const RayHit& hit, const TriangleMesh& mesh,
                                const InstanceFrames& frames, SurfaceDetail detail,
                                const TriangleMesh* later = nullptr, double blend = 0.0) const;
    SurfaceHit sphere_surface(const Ray& ray, const RayHit& hit, const Sphere& sphere,
                              const InstanceFrames& frames) const;

    std::shared_ptr<const SceneDesc> m_shared;  // shared with the scene's poses
    const SceneDesc& m_desc;
    double m_time_s = 0.0;
    double m_span = 0.0;  // > 0: over an interval (during())
    bool m_moving = false;
    std::vector<InstanceFrames> m_frames;
    std::vector<bool> m_deforms;                            // per prototype
    std::vector<const Prototype*> m_prototypes;             // per prototype, at m_time_s
    std::vector<std::shared_ptr<const Prototype>> m_poses;  // owned by this scene
    std::vector<std::vector<const Prototype*>> m_steps;     // per prototype, over m_span
    std::unique_ptr<RayTracer> m_tracer;
    std::unique_ptr<Emitters> m_emitters;
};

}  // namespace depthsim::sim
