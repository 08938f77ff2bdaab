#include "sim/ray_tracer.h"

#include "sim/error.h"
#include "sim/scene_desc.h"
#include "sim/trace_clock.h"

#include <Eigen/QR>
#include <embree3/rtcore.h>
#include <fmt/format.h>

#include <algorithm>
#include <mutex>
#include <string>
#include <vector>

namespace depthsim::sim {

namespace {

const char* embree_error_name(RTCError code) {
    switch (code) {
        case RTC_ERROR_NONE:
            return "no error";
        case RTC_ERROR_UNKNOWN:
            return "unknown error";
        case RTC_ERROR_INVALID_ARGUMENT:
            return "invalid argument";
        case RTC_ERROR_INVALID_OPERATION:
            return "invalid operation";
        case RTC_ERROR_OUT_OF_MEMORY:
            return "out of memory";
        case RTC_ERROR_UNSUPPORTED_CPU:
            return "unsupported CPU";
        case RTC_ERROR_CANCELLED:
            return "cancelled";
    }
    return "unknown error";
}

// Collects the first error Embree reports through its callback, so the operation
// that caused it can throw with Embree's own explanation.
struct ErrorSink {
    std::mutex mutex;
    std::string message;
};

void on_embree_error(void* user, RTCError code, const char* text) {
    auto* sink = static_cast<ErrorSink*>(user);
    std::lock_guard lock(sink->mutex);
    if (sink->message.empty()) {
        sink->message = fmt::format("{} ({})", embree_error_name(code), text ? text : "");
    }
}

// Rays converted and traced per Embree stream call: a whole 16x16 camera tile, so
// Embree can form its own packets from it.
constexpr std::size_t kBatch = 256;

// Embree's ray time in [0, 1] for scene time `time_s` in a tracer over [t0, t0 + span]
// (span 0: a tracer at one time, where every ray has time 0).
inline float ray_time(double time_s, double t0, double span) {
    if (!(span > 0.0)) return 0.0f;
    return static_cast<float>(std::clamp((time_s - t0) / span, 0.0, 1.0));
}

inline void set_ray(const Ray& ray, RTCRay& r, float time) {
    r.org_x = static_cast<float>(ray.origin.x());
    r.org_y = static_cast<float>(ray.origin.y());
    r.org_z = static_cast<float>(ray.origin.z());
    r.dir_x = static_cast<float>(ray.direction.x());
    r.dir_y = static_cast<float>(ray.direction.y());
    r.dir_z = static_cast<float>(ray.direction.z());
    r.tnear = static_cast<float>(ray.t_min);
    r.tfar = static_cast<float>(ray.t_max);
    r.time = time;
    r.mask = 0xFFFFFFFFu;
    r.id = 0;
    r.flags = 0;
}

inline void set_ray_hit(const Ray& ray, RTCRayHit& rh, float time) {
    set_ray(ray, rh.ray, time);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

inline RayHit to_hit(const RTCRayHit& rh) {
    RayHit hit;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
    hit.t = rh.ray.tfar;
    hit.b1 = rh.hit.u;
    hit.b2 = rh.hit.v;
    hit.instance = rh.hit.instID[0];
    hit.geometry = rh.hit.geomID;
    hit.primitive = rh.hit.primID;
    return hit;
}

}  // namespace

struct RayTracer::Impl {
    // Shared by the tracers of one device (a scene and its poses at other times): the
    // device's error callback writes to it.
    std::shared_ptr<ErrorSink> errors = std::make_shared<ErrorSink>();
    RTCDevice device = nullptr;
    std::vector<RTCScene> prototypes;
    RTCScene top = nullptr;
    TraceClock* trace_clock = nullptr;  // when set, every query opens with a Scope on it
    // A tracer over the interval [t0, t0 + span] of scene time (span > 0): moving instances
    // have Embree time steps across it and each ray traces at its own time.
    double t0 = 0.0;
    double span = 0.0;
    float time_of(const Ray& ray) const { return ray_time(ray.time_s, t0, span); }

    ~Impl() {
        for (RTCScene s : prototypes) rtcReleaseScene(s);
        if (top) rtcReleaseScene(top);
        if (device) rtcReleaseDevice(device);
    }

    void check(const char* operation) {
        std::lock_guard lock(errors->mutex);
        if (!errors->message.empty()) {
            throw IoError(fmt::format("Embree: {} failed: {}", operation, errors->message));
        }
    }

    // A mesh with one time step per entry of `steps` (the same triangles, moved vertices).
    void add_mesh(RTCScene scene, std::span<const TriangleMesh* const> steps, unsigned id);
    void add_sphere(RTCScene scene, const Sphere& sphere, unsigned id);
    // A prototype from its poses (one: still; several: time steps).
    RTCScene build_prototype(std::span<const Prototype* const> steps);
    // Replaces the shared BVHs of `posed` by BVHs of their poses.
    void replace(std::span<const PosedPrototype> posed) {
        for (const PosedPrototype& p : posed) {
            DS_CHECK(p.index < prototypes.size() && !p.steps.empty() &&
                         p.steps.size() <= RTC_MAX_TIME_STEP_COUNT,
                     "prototype {}, {} poses", p.index, p.steps.size());
            RTCScene built = build_prototype(p.steps);
            rtcReleaseScene(prototypes[p.index]);
            prototypes[p.index] = built;
        }
    }
    // Uses `base`'s device, error sink and prototype BVHs (retained, not rebuilt).
    void share(const Impl& base) {
        device = base.device;
        rtcRetainDevice(device);
        errors = base.errors;
        for (RTCScene prototype : base.prototypes) {
            rtcRetainScene(prototype);
            prototypes.push_back(prototype);
        }
    }
    // The instances of `scene`, placed by `world_from_object` (or their own transforms);
    // with a span, the moving ones by their trajectories at `steps` times across it.
    void build_top(const SceneDesc& scene, std::span<const Affine3d> world_from_object,
                   int steps = 1);
};

namespace {

// `a` as Embree's quaternion decomposition (T R M, M upper triangular: scale, skew and
// shift), so that Embree interpolates its rotation by slerp between time steps. The
// rotation comes from a QR decomposition with M's diagonal made positive (negated for a
// mirror, which then keeps R proper).
RTCQuaternionDecomposition decomposition(const Affine3d& a) {
    const Eigen::HouseholderQR<Mat3d> qr(a.linear());
    Mat3d q = qr.householderQ();
    Mat3d m = qr.matrixQR().triangularView<Eigen::Upper>();
    for (int i = 0; i < 3; ++i) {
        if (m(i, i) < 0.0) {
            m.row(i) *= -1.0;
            q.col(i) *= -1.0;
        }
    }
    if (q.determinant() < 0.0) {
        m.row(2) *= -1.0;
        q.col(2) *= -1.0;
    }
    const Eigen::Quaterniond r(q);
    RTCQuaternionDecomposition d;
    rtcInitQuaternionDecomposition(&d);
    d.scale_x = static_cast<float>(m(0, 0));
    d.skew_xy = static_cast<float>(m(0, 1));
    d.skew_xz = static_cast<float>(m(0, 2));
    d.scale_y = static_cast<float>(m(1, 1));
    d.skew_yz = static_cast<float>(m(1, 2));
    d.scale_z = static_cast<float>(m(2, 2));
    d.shift_x = d.shift_y = d.shift_z = 0.0f;
    d.quaternion_r = static_cast<float>(r.w());
    d.quaternion_i = static_cast<float>(r.x());
    d.quaternion_j = static_cast<float>(r.y());
    d.quaternion_k = static_cast<float>(r.z());
    d.translation_x = static_cast<float>(a.translation().x());
    d.translation_y = static_cast<float>(a.translation().y());
    d.translation_z = static_cast<float>(a.translation().z());
    return d;
}

}  // namespace

void RayTracer::Impl::add_mesh(RTCScene scene, std::span<const TriangleMesh* const> steps,
                               unsigned id) {
    const TriangleMesh& mesh = *steps.front();
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (steps.size() > 1) rtcSetGeometryTimeStepCount(geom, static_cast<unsigned>(steps.size()));
    // Buffers from rtcSetNewGeometryBuffer are owned and padded by Embree.
    for (std::size_t k = 0; k < steps.size(); ++k) {
        const std::vector<Vec3f>& positions = steps[k]->positions;
        DS_CHECK(positions.size() == mesh.positions.size(), "time step {}: {} vertices, not {}", k,
                 positions.size(), mesh.positions.size());
        auto* vertices = static_cast<float*>(
            rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, static_cast<unsigned>(k),
                                    RTC_FORMAT_FLOAT3, 3 * sizeof(float), positions.size()));
        check("rtcSetNewGeometryBuffer(vertex)");
        for (std::size_t i = 0; i < positions.size(); ++i) {
            vertices[3 * i + 0] = positions[i].x();
            vertices[3 * i + 1] = positions[i].y();
            vertices[3 * i + 2] = positions[i].z();
        }
    }
    auto* indices = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), mesh.triangles.size()));
    check("rtcSetNewGeometryBuffer(index)");
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        for (int k = 0; k < 3; ++k) indices[3 * i + k] = mesh.triangles[i][k];
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(scene, geom, id);
    rtcReleaseGeometry(geom);
    check("attaching a triangle mesh");
}

void RayTracer::Impl::add_sphere(RTCScene scene, const Sphere& sphere, unsigned id) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* vertex = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1));
    check("rtcSetNewGeometryBuffer(sphere)");
    vertex[0] = static_cast<float>(sphere.center.x());
    vertex[1] = static_cast<float>(sphere.center.y());
    vertex[2] = static_cast<float>(sphere.center.z());
    vertex[3] = static_cast<float>(sphere.radius);
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(scene, geom, id);
    rtcReleaseGeometry(geom);
    check("attaching a sphere");
}

RTCScene RayTracer::Impl::build_prototype(std::span<const Prototype* const> steps) {
    const Prototype& prototype = *steps.front();
    RTCScene scene = rtcNewScene(device);
    check("rtcNewScene");
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    std::vector<const TriangleMesh*> meshes(steps.size());
    for (std::size_t g = 0; g < prototype.geometries.size(); ++g) {
        const Geometry& geometry = prototype.geometries[g];
        if (const auto* mesh = std::get_if<TriangleMesh>(&geometry)) {
            for (std::size_t k = 0; k < steps.size(); ++k) {
                DS_CHECK(steps[k]->geometries.size() == prototype.geometries.size(), "pose {}", k);
                meshes[k] = &std::get<TriangleMesh>(steps[k]->geometries[g]);
            }
            if (!mesh->triangles.empty()) add_mesh(scene, meshes, static_cast<unsigned>(g));
        } else {
            add_sphere(scene, std::get<Sphere>(geometry), static_cast<unsigned>(g));
        }
    }
    rtcCommitScene(scene);
    check("building a prototype BVH");
    return scene;
}

RayTracer::RayTracer(const SceneDesc& scene) : m_impl(std::make_unique<Impl>()) {
    Impl& impl = *m_impl;
    impl.device = rtcNewDevice(nullptr);
    if (impl.device == nullptr) {
        throw IoError(fmt::format("Embree: rtcNewDevice failed: {}",
                                  embree_error_name(rtcGetDeviceError(nullptr))));
    }
    rtcSetDeviceErrorFunction(impl.device, &on_embree_error, impl.errors.get());

    for (const Prototype& prototype : scene.prototypes) {
        const Prototype* one[] = {&prototype};
        impl.prototypes.push_back(impl.build_prototype(one));
    }
    impl.build_top(scene, {});
}

RayTracer::RayTracer(const RayTracer& base, const SceneDesc& scene,
                     std::span<const Affine3d> world_from_object,
                     std::span<const PosedPrototype> posed)
    : m_impl(std::make_unique<Impl>()) {
    Impl& impl = *m_impl;
    impl.share(*base.m_impl);
    for (const PosedPrototype& p : posed) {
        DS_CHECK(p.steps.size() == 1, "prototype {}: {} poses at one time", p.index,
                 p.steps.size());
    }
    impl.replace(posed);
    impl.build_top(scene, world_from_object);
}

RayTracer::RayTracer(const RayTracer& base, const SceneDesc& scene, double t0, double t1, int steps,
                     std::span<const PosedPrototype> posed)
    : m_impl(std::make_unique<Impl>()) {
    DS_CHECK(t1 > t0 && steps >= 2 && steps <= RTC_MAX_TIME_STEP_COUNT, "[{}, {}], {} steps", t0,
             t1, steps);
    Impl& impl = *m_impl;
    impl.share(*base.m_impl);
    impl.t0 = t0;
    impl.span = t1 - t0;
    impl.replace(posed);
    impl.build_top(scene, {}, steps);
}

void RayTracer::Impl::build_top(const SceneDesc& scene, std::span<const Affine3d> world_from_object,
                                int steps) {
    DS_CHECK(world_from_object.empty() || world_from_object.size() == scene.instances.size(),
             "{} transforms for {} instances", world_from_object.size(), scene.instances.size());
    top = rtcNewScene(device);
    check("rtcNewScene(top)");
    rtcSetSceneFlags(top, RTC_SCENE_FLAG_ROBUST);
    for (std::size_t i = 0; i < scene.instances.size(); ++i) {
        const Instance& instance = scene.instances[i];
        DS_CHECK(instance.prototype < prototypes.size(), "instance {} prototype {}", i,
                 instance.prototype);
        RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(geom, prototypes[instance.prototype]);
        if (steps > 1 && instance.moving()) {
            rtcSetGeometryTimeStepCount(geom, static_cast<unsigned>(steps));
            for (int k = 0; k < steps; ++k) {
                const double time_s = t0 + span * k / (steps - 1);
                const RTCQuaternionDecomposition d =
                    decomposition(instance.world_from_object_at(time_s));
                rtcSetGeometryTransformQuaternion(geom, static_cast<unsigned>(k), &d);
            }
        } else {
            const Affine3d placement = !world_from_object.empty() ? world_from_object[i]
                                       : span > 0.0 ? instance.world_from_object_at(t0 + 0.5 * span)
                                                    : instance.world_from_object;
            const Eigen::Matrix<float, 4, 4> m = placement.matrix().cast<float>();
            // Column-major 3x4 as Embree expects for RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR.
            float xfm[12];
            for (int c = 0; c < 4; ++c) {
                for (int r = 0; r < 3; ++r) xfm[3 * c + r] = m(r, c);
            }
            rtcSetGeometryTransform(geom, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
        }
        rtcCommitGeometry(geom);
        rtcAttachGeometryByID(top, geom, static_cast<unsigned>(i));
        rtcReleaseGeometry(geom);
        check("attaching an instance");
    }
    rtcCommitScene(top);
    check("building the top-level BVH");
}

RayTracer::~RayTracer() = default;

RayHit RayTracer::intersect(const Ray& ray) const {
    const TraceClock::Scope timed(m_impl->trace_clock);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    alignas(16) RTCRayHit rh;
    set_ray_hit(ray, rh, m_impl->time_of(ray));
    rtcIntersect1(m_impl->top, &context, &rh);
    return to_hit(rh);
}

void RayTracer::intersect(std::span<const Ray> rays, std::span<RayHit> hits, bool coherent) const {
    const TraceClock::Scope timed(m_impl->trace_clock);
    DS_CHECK(rays.size() == hits.size(), "{} rays, {} hits", rays.size(), hits.size());
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags =
        coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    alignas(64) RTCRayHit batch[kBatch];
    for (std::size_t start = 0; start < rays.size(); start += kBatch) {
        const std::size_t n = std::min(kBatch, rays.size() - start);
        for (std::size_t i = 0; i < n; ++i) {
            set_ray_hit(rays[start + i], batch[i], m_impl->time_of(rays[start + i]));
        }
        rtcIntersect1M(m_impl->top, &context, batch, static_cast<unsigned>(n), sizeof(RTCRayHit));
        for (std::size_t i = 0; i < n; ++i) hits[start + i] = to_hit(batch[i]);
    }
}

void RayTracer::intersect_coherent(const Vec3d& origin, std::span<const Vec3d> directions,
                                   std::span<RayHit> hits) const {
    const TraceClock::Scope timed(m_impl->trace_clock);
    DS_CHECK(directions.size() == hits.size(), "{} rays, {} hits", directions.size(), hits.size());
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    constexpr std::size_t kLanes = 16;
    const float org[3] = {static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                          static_cast<float>(origin.z())};
    alignas(64) RTCRayHit16 packet;
    alignas(64) int valid[kLanes];
    for (std::size_t start = 0; start < directions.size(); start += kLanes) {
        const std::size_t n = std::min(kLanes, directions.size() - start);
        for (std::size_t k = 0; k < kLanes; ++k) {
            // Lanes past the end trace nothing; they repeat the last ray so that every
            // field Embree may read is set.
            const Vec3d& d = directions[start + std::min(k, n - 1)];
            valid[k] = k < n ? -1 : 0;
            packet.ray.org_x[k] = org[0];
            packet.ray.org_y[k] = org[1];
            packet.ray.org_z[k] = org[2];
            packet.ray.dir_x[k] = static_cast<float>(d.x());
            packet.ray.dir_y[k] = static_cast<float>(d.y());
            packet.ray.dir_z[k] = static_cast<float>(d.z());
            packet.ray.tnear[k] = 0.0f;
            packet.ray.tfar[k] = kInfF;
            packet.ray.time[k] = 0.0f;
            packet.ray.mask[k] = 0xFFFFFFFFu;
            packet.ray.id[k] = 0;
            packet.ray.flags[k] = 0;
            packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            packet.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
            packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, m_impl->top, &context, &packet);
        for (std::size_t k = 0; k < n; ++k) {
            RayHit& hit = hits[start + k];
            if (packet.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
                hit = RayHit{};
                continue;
            }
            hit.t = packet.ray.tfar[k];
            hit.b1 = packet.hit.u[k];
            hit.b2 = packet.hit.v[k];
            hit.instance = packet.hit.instID[0][k];
            hit.geometry = packet.hit.geomID[k];
            hit.primitive = packet.hit.primID[k];
        }
    }
}

void RayTracer::intersect_coherent(const Vec3d& origin, const CoherentRays& rays,
                                   const CoherentHits& hits) const {
    const TraceClock::Scope timed(m_impl->trace_clock);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    constexpr std::size_t kLanes = 16;
    alignas(64) RTCRayHit16 packet;
    alignas(64) int valid[kLanes];
    // The fields every packet shares; lanes past the end or inactive trace nothing, but
    // every field Embree may read is set.
    for (std::size_t k = 0; k < kLanes; ++k) {
        packet.ray.org_x[k] = static_cast<float>(origin.x());
        packet.ray.org_y[k] = static_cast<float>(origin.y());
        packet.ray.org_z[k] = static_cast<float>(origin.z());
        packet.ray.tnear[k] = 0.0f;
        packet.ray.time[k] = 0.0f;
        packet.ray.mask[k] = 0xFFFFFFFFu;
        packet.ray.id[k] = 0;
        packet.ray.flags[k] = 0;
    }
    for (std::size_t start = 0; start < rays.count; start += kLanes) {
        const std::size_t n = std::min(kLanes, rays.count - start);
        for (std::size_t k = 0; k < kLanes; ++k) {
            const std::size_t i = start + std::min(k, n - 1);
            valid[k] = k < n && (rays.valid == nullptr || rays.valid[i] != 0) ? -1 : 0;
            packet.ray.dir_x[k] = rays.dir_x[i];
            packet.ray.dir_y[k] = rays.dir_y[i];
            packet.ray.dir_z[k] = rays.dir_z[i];
            packet.ray.tfar[k] = kInfF;
            packet.hit.u[k] = 0.0f;
            packet.hit.v[k] = 0.0f;
            packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            packet.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
            packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, m_impl->top, &context, &packet);
        for (std::size_t k = 0; k < n; ++k) {
            const bool hit = packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
            hits.t[start + k] = hit ? packet.ray.tfar[k] : kInfF;
            hits.b1[start + k] = packet.hit.u[k];
            hits.b2[start + k] = packet.hit.v[k];
            hits.instance[start + k] = hit ? packet.hit.instID[0][k] : kNoId;
            hits.geometry[start + k] = packet.hit.geomID[k];
            hits.primitive[start + k] = packet.hit.primID[k];
        }
    }
}

namespace {

// Sets packet lane k to `ray`, rounded as set_ray rounds it; `valid` says whether it is traced.
template <typename Packet>
inline void set_packet_ray(const Ray& ray, bool active, int k, Packet& r, int* valid, float time) {
    valid[k] = active ? -1 : 0;
    r.org_x[k] = static_cast<float>(ray.origin.x());
    r.org_y[k] = static_cast<float>(ray.origin.y());
    r.org_z[k] = static_cast<float>(ray.origin.z());
    r.dir_x[k] = static_cast<float>(ray.direction.x());
    r.dir_y[k] = static_cast<float>(ray.direction.y());
    r.dir_z[k] = static_cast<float>(ray.direction.z());
    r.tnear[k] = static_cast<float>(ray.t_min);
    r.tfar[k] = static_cast<float>(ray.t_max);
    r.time[k] = time;
    r.mask[k] = 0xFFFFFFFFu;
    r.id[k] = 0;
    r.flags[k] = 0;
}

RTCIntersectContext packet_context(bool coherent) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags =
        coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    return context;
}

}  // namespace

void RayTracer::intersect_packet(std::span<const Ray> rays, std::span<const std::uint8_t> active,
                                 std::span<RayHit> hits, bool coherent) const {
    DS_CHECK(
        rays.size() <= kPacketSize && active.size() == rays.size() && hits.size() == rays.size(),
        "{} rays, {} flags, {} hits", rays.size(), active.size(), hits.size());
    const TraceClock::Scope timed(m_impl->trace_clock);
    RTCIntersectContext context = packet_context(coherent);
    alignas(64) RTCRayHit16 packet;
    alignas(64) int valid[kPacketSize];
    for (std::size_t k = 0; k < kPacketSize; ++k) {
        // Lanes past the end repeat ray 0 untraced, so that every field Embree reads is set.
        const bool inside = k < rays.size();
        const Ray& ray = rays[inside ? k : 0];
        set_packet_ray(ray, inside && active[k] != 0, static_cast<int>(k), packet.ray, valid,
                       m_impl->time_of(ray));
        packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, m_impl->top, &context, &packet);
    for (std::size_t k = 0; k < rays.size(); ++k) {
        RayHit& hit = hits[k];
        hit = RayHit{};
        if (!valid[k] || packet.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
        hit.t = packet.ray.tfar[k];
        hit.b1 = packet.hit.u[k];
        hit.b2 = packet.hit.v[k];
        hit.instance = packet.hit.instID[0][k];
        hit.geometry = packet.hit.geomID[k];
        hit.primitive = packet.hit.primID[k];
    }
}

void RayTracer::occluded_packet(std::span<const Ray> rays, std::span<const std::uint8_t> active,
                                std::span<std::uint8_t> blocked) const {
    DS_CHECK(
        rays.size() <= kPacketSize && active.size() == rays.size() && blocked.size() == rays.size(),
        "{} rays, {} flags, {} outputs", rays.size(), active.size(), blocked.size());
    const TraceClock::Scope timed(m_impl->trace_clock);
    RTCIntersectContext context = packet_context(false);
    alignas(64) RTCRay16 packet;
    alignas(64) int valid[kPacketSize];
    for (std::size_t k = 0; k < kPacketSize; ++k) {
        const bool inside = k < rays.size();
        const Ray& ray = rays[inside ? k : 0];
        set_packet_ray(ray, inside && active[k] != 0, static_cast<int>(k), packet, valid,
                       m_impl->time_of(ray));
    }
    rtcOccluded16(valid, m_impl->top, &context, &packet);
    // Embree marks an occluded ray by setting its tfar to -inf.
    for (std::size_t k = 0; k < rays.size(); ++k) {
        blocked[k] = valid[k] && packet.tfar[k] < 0.0f ? 1 : 0;
    }
}

bool RayTracer::occluded(const Ray& ray) const {
    const TraceClock::Scope timed(m_impl->trace_clock);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    alignas(16) RTCRay r;
    set_ray(ray, r, m_impl->time_of(ray));
    rtcOccluded1(m_impl->top, &context, &r);
    return r.tfar < 0.0f;
}

void RayTracer::set_trace_clock(TraceClock* clock) { m_impl->trace_clock = clock; }

void* RayTracer::native_scene() const { return m_impl->top; }

}  // namespace depthsim::sim
