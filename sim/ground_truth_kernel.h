// The ground-truth kernel of sim/ground_truth_hits.cpp for one SIMD level: a level part
// (sim/simd_lanes_levels.h), no include guard, included there once per level; its vectors
// of doubles have LevelIsa::kLanes / 2 lanes.
//
// It is written once with GCC vector types, so that each level runs the same operations
// lane by lane: IEEE arithmetic, no fused multiply-add (-ffp-contract=off), gathers as
// loads lane by lane (on the development machine's AMD EPYC about 3 times faster per
// element than its gather instructions), selects for branches. Every level therefore
// gives the same bits: the arithmetic of Scene::triangle_surface, with every sum taken
// left to right as written here.

#ifndef DEPTHSIM_LANES_LEVEL_PART
#error "sim/ground_truth_kernel.h is a level part: include it through sim/simd_lanes_levels.h"
#endif

constexpr int kLanes = LevelIsa::kLanes / 2;
using Vd = double __attribute__((vector_size(8 * kLanes)));
using Vm = std::int64_t __attribute__((vector_size(8 * kLanes)));  // Vd comparisons
using Vf = float __attribute__((vector_size(4 * kLanes)));
using Vu = std::uint32_t __attribute__((vector_size(4 * kLanes)));

// Lanes [0, count) from p; the lanes past count repeat lane count - 1 (count >= 1), so
// that they index what that lane indexes.
template <typename V, typename T>
inline V load(const T* p, int count) {
    V v;
    if (count == kLanes) {
        std::memcpy(&v, p, sizeof v);
        return v;
    }
    for (int k = 0; k < kLanes; ++k) v[k] = p[std::min(k, count - 1)];
    return v;
}

inline Vd load_double(const float* p, int count) {
    return __builtin_convertvector(load<Vf>(p, count), Vd);
}

template <typename V, typename T>
inline void store(T* p, V v, int count) {
    if (count == kLanes) {
        std::memcpy(p, &v, sizeof v);
        return;
    }
    for (int k = 0; k < count; ++k) p[k] = v[k];
}

// The `n` consecutive components of each lane's element `index` of an array of
// `stride` floats per element, in double.
template <int n>
inline void gather_components(const float* base, std::uint32_t stride, Vu index, Vd* out) {
    for (int c = 0; c < n; ++c) {
        Vf v = {};
        for (int k = 0; k < kLanes; ++k) v[k] = base[stride * index[k] + c];
        out[c] = __builtin_convertvector(v, Vd);
    }
}

inline Vu gather(const std::uint32_t* base, Vu index) {
    Vu v;
    for (int k = 0; k < kLanes; ++k) v[k] = base[index[k]];
    return v;
}

inline Vd broadcast(double x) { return Vd{} + x; }

inline Vd vsqrt(Vd x) {
    for (int k = 0; k < kLanes; ++k) x[k] = std::sqrt(x[k]);
    return x;
}

// |x| <= the largest double: finite (false for NaN too).
inline Vm finite(Vd x) {
    const Vm magnitude = reinterpret_cast<Vm>(x) & std::numeric_limits<std::int64_t>::max();
    return reinterpret_cast<Vd>(magnitude) <= std::numeric_limits<double>::max();
}

// a x + b y + c z, summed left to right.
inline Vd dot(const double* row, Vd x, Vd y, Vd z) { return row[0] * x + row[1] * y + row[2] * z; }

// Whether any lane of `m` is set.
inline bool any(Vm m) {
    std::int64_t bits = 0;
    for (int k = 0; k < kLanes; ++k) bits |= m[k];
    return bits != 0;
}

// The rays one pass of complete_run takes (kBlock / kLanes vectors). complete_run works
// in passes over a block (indices, positions, Möller–Trumbore, normals, uv), so that a
// pass that is not asked for is skipped whole; one long pass per vector measured no
// faster.
constexpr int kBlock = 64;
constexpr int kVectors = kBlock / kLanes;

// Per-vector values handed from one pass to the next.
struct Block {
    Vu i0[kVectors], i1[kVectors], i2[kVectors];           // vertex indices
    Vd p0[3][kVectors], e1[3][kVectors], e2[3][kVectors];  // object frame
    Vd b1[kVectors], b2[kVectors];                         // barycentrics of vertices 1, 2
    Vd g[3][kVectors];                                     // face normal, output frame
};

// The vertex indices of each ray's triangle.
inline void indices_pass(const MeshRun& run, const RunArrays& a, int vectors, int count, Block& b) {
    for (int v = 0; v < vectors; ++v) {
        const int c = v == vectors - 1 ? count : kLanes;
        const Vu p = 3u * load<Vu>(a.primitive + v * kLanes, c);
        b.i0[v] = gather(run.triangles, p);
        b.i1[v] = gather(run.triangles, p + 1u);
        b.i2[v] = gather(run.triangles, p + 2u);
    }
}

// Vertex 0 and the edges e1 = p1 - p0, e2 = p2 - p0 of each ray's triangle.
inline void positions_pass(const MeshRun& run, int vectors, Block& b) {
    for (int v = 0; v < vectors; ++v) {
        Vd p1[3], p2[3], p0[3];
        gather_components<3>(run.positions, 3, b.i0[v], p0);
        gather_components<3>(run.positions, 3, b.i1[v], p1);
        gather_components<3>(run.positions, 3, b.i2[v], p2);
        for (int k = 0; k < 3; ++k) {
            b.p0[k][v] = p0[k];
            b.e1[k][v] = p1[k] - p0[k];
            b.e2[k][v] = p2[k] - p0[k];
        }
    }
}

// Möller–Trumbore in double precision in the object frame (refine_triangle in
// sim/scene.cpp, branch-free): t and the barycentrics, Embree's where the exact answer is
// ill-conditioned or off the triangle, and the face normal e1 x e2 turned toward the
// origin (det = e1.(d x e2) = -d.(e1 x e2), so it faces the origin where det > 0) mapped
// to the output frame. An affine map keeps the ray parameter, so t found in the object
// frame is t in the world.
inline void refine_pass(const MeshRun& run, const RunArrays& a, int vectors, int count, Block& b) {
    constexpr double kEdge = 1e-4;  // see refine_triangle
    const double* m = run.object_from_world.m;
    const double* f = run.frame_normal_from_object.m;
    for (int v = 0; v < vectors; ++v) {
        const int c = v == vectors - 1 ? count : kLanes;
        const int o = v * kLanes;
        const Vd wx = load<Vd>(a.dir_x + o, c), wy = load<Vd>(a.dir_y + o, c),
                 wz = load<Vd>(a.dir_z + o, c);
        const Vd dx = dot(m, wx, wy, wz), dy = dot(m + 3, wx, wy, wz), dz = dot(m + 6, wx, wy, wz);
        const Vd e1x = b.e1[0][v], e1y = b.e1[1][v], e1z = b.e1[2][v];
        const Vd e2x = b.e2[0][v], e2y = b.e2[1][v], e2z = b.e2[2][v];
        const Vd tx = run.origin[0] - b.p0[0][v], ty = run.origin[1] - b.p0[1][v],
                 tz = run.origin[2] - b.p0[2][v];
        const Vd px = dy * e2z - dz * e2y;
        const Vd py = dz * e2x - dx * e2z;
        const Vd pz = dx * e2y - dy * e2x;
        const Vd det = e1x * px + e1y * py + e1z * pz;
        const Vd e1n = e1x * e1x + e1y * e1y + e1z * e1z;
        const Vd e2n = e2x * e2x + e2y * e2y + e2z * e2z;
        const Vd dn = dx * dx + dy * dy + dz * dz;
        // A ray within ~1e-9 rad of the triangle's plane gives an ill-conditioned
        // solution (|det| > 1e-9 |e1| |e2| |d|, squared).
        const Vd bound = 1e-18 * e1n * e2n * dn;
        const Vd inv = 1.0 / det;
        const Vd qx = ty * e1z - tz * e1y;
        const Vd qy = tz * e1x - tx * e1z;
        const Vd qz = tx * e1y - ty * e1x;
        const Vd t = (e2x * qx + e2y * qy + e2z * qz) * inv;
        const Vd r1 = (tx * px + ty * py + tz * pz) * inv;
        const Vd r2 = (dx * qx + dy * qy + dz * qz) * inv;
        const Vm ok = (det * det > bound) & finite(det) & (r1 >= -kEdge) & (r2 >= -kEdge) &
                      (r1 + r2 <= 1.0 + kEdge) & finite(t);
        store(a.t + o, ok ? t : load_double(a.hit_t + o, c), c);
        b.b1[v] = ok ? r1 : load_double(a.hit_b1 + o, c);
        b.b2[v] = ok ? r2 : load_double(a.hit_b2 + o, c);
        const Vd side = det < 0.0 ? broadcast(-1.0) : broadcast(1.0);
        const Vd nx = side * (e1y * e2z - e1z * e2y);
        const Vd ny = side * (e1z * e2x - e1x * e2z);
        const Vd nz = side * (e1x * e2y - e1y * e2x);
        for (int k = 0; k < 3; ++k) b.g[k][v] = dot(f + 3 * k, nx, ny, nz);
        store(a.face_x + o, b.g[0][v], c);
        store(a.face_y + o, b.g[1][v], c);
        store(a.face_z + o, b.g[2][v], c);
    }
}

// b0 a0 + b1 a1 + b2 a2 of each of the n components of a vertex attribute, b0 = 1 - b1 - b2.
template <int n>
inline void interpolate(const float* attribute, const Block& b, int v, Vd* out) {
    const Vd b0 = 1.0 - b.b1[v] - b.b2[v];
    Vd a0[n], a1[n], a2[n];
    gather_components<n>(attribute, n, b.i0[v], a0);
    gather_components<n>(attribute, n, b.i1[v], a1);
    gather_components<n>(attribute, n, b.i2[v], a2);
    for (int c = 0; c < n; ++c) out[c] = b0 * a0[c] + b.b1[v] * a1[c] + b.b2[v] * a2[c];
}

// The unit shading normal in the output frame with triangle_surface's rules: the
// interpolated vertex normal, or the face normal where the mesh has none, on the side of
// the face the ray hit (decided in the output frame: a rotation keeps the sign of a dot
// product). Returns whether some lane's is not finite.
inline bool normal_pass(const MeshRun& run, const RunArrays& a, int vectors, int count,
                        const Block& b) {
    const double* f = run.frame_normal_from_object.m;
    Vm bad = Vm{};
    for (int v = 0; v < vectors; ++v) {
        const int c = v == vectors - 1 ? count : kLanes;
        const int o = v * kLanes;
        const Vd gx = b.g[0][v], gy = b.g[1][v], gz = b.g[2][v];
        Vd sx = gx, sy = gy, sz = gz;
        if (run.normals != nullptr) {
            Vd vn[3];
            interpolate<3>(run.normals, b, v, vn);
            sx = dot(f, vn[0], vn[1], vn[2]);
            sy = dot(f + 3, vn[0], vn[1], vn[2]);
            sz = dot(f + 6, vn[0], vn[1], vn[2]);
        }
        const Vd is = 1.0 / vsqrt(sx * sx + sy * sy + sz * sz);
        const Vd ux = sx * is, uy = sy * is, uz = sz * is;
        const Vd side = ux * gx + uy * gy + uz * gz < 0.0 ? broadcast(-1.0) : broadcast(1.0);
        const Vd nx = side * ux, ny = side * uy, nz = side * uz;
        // Lanes past `c` repeat a lane that is stored, so they add nothing new here.
        bad |= ~(finite(nx) & finite(ny) & finite(nz));
        store(a.normal_x + o, nx, c);
        store(a.normal_y + o, ny, c);
        store(a.normal_z + o, nz, c);
    }
    return any(bad);
}

// TEXCOORD_0, NaN where the mesh has none.
inline void texcoord_pass(const MeshRun& run, const RunArrays& a, int vectors, int count,
                          const Block& b) {
    for (int v = 0; v < vectors; ++v) {
        const int c = v == vectors - 1 ? count : kLanes;
        const int o = v * kLanes;
        Vd uv[2] = {broadcast(std::numeric_limits<double>::quiet_NaN()),
                    broadcast(std::numeric_limits<double>::quiet_NaN())};
        if (run.texcoords != nullptr) interpolate<2>(run.texcoords, b, v, uv);
        store(a.u + o, uv[0], c);
        store(a.v + o, uv[1], c);
    }
}

// Completes rays [0, n) of `run` (RunArrays offset to its first ray): t, the shading
// normal, TEXCOORD_0, and the face normal in the output frame for fall_back. Returns
// whether some shading normal is not finite (then the caller falls back).
inline bool complete_run(const MeshRun& run, const RunArrays& a, std::size_t n) {
    bool bad = false;
    Block b;
    for (std::size_t first = 0; first < n; first += kBlock) {
        const int rays = static_cast<int>(std::min<std::size_t>(kBlock, n - first));
        const int vectors = (rays + kLanes - 1) / kLanes;
        const int count = rays - (vectors - 1) * kLanes;  // rays in the last vector
        // (null arrays stay null: not asked for)
        const auto from = [first](double* p) { return p == nullptr ? nullptr : p + first; };
        const RunArrays at{
            a.primitive + first, a.hit_t + first,  a.hit_b1 + first, a.hit_b2 + first,
            a.dir_x + first,     a.dir_y + first,  a.dir_z + first,  a.t + first,
            from(a.normal_x),    from(a.normal_y), from(a.normal_z), from(a.u),
            from(a.v),           a.face_x + first, a.face_y + first, a.face_z + first};
        indices_pass(run, at, vectors, count, b);
        positions_pass(run, vectors, b);
        refine_pass(run, at, vectors, count, b);
        if (a.normal_x != nullptr) bad = normal_pass(run, at, vectors, count, b) || bad;
        if (a.u != nullptr) texcoord_pass(run, at, vectors, count, b);
    }
    return bad;
}
