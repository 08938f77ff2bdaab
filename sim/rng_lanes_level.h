// The array loops of sim/rng_lanes.cpp over the lane kernels, for one SIMD level: a level
// part (sim/simd_lanes_levels.h), no include guard.

#ifndef DEPTHSIM_LANES_LEVEL_PART
#error "sim/rng_lanes_level.h is a level part: include it through sim/simd_lanes_levels.h"
#endif

#include "sim/rng_lanes_kernels.h"

template <class Isa>
void philox_all(std::span<const std::array<std::uint32_t, 4>> counters, const sim::RngKey& key,
                std::span<std::array<std::uint32_t, 4>> out) {
    using U32 = typename Isa::U32;
    for (std::size_t first = 0; first < counters.size(); first += Isa::kLanes) {
        const int n = static_cast<int>(std::min<std::size_t>(Isa::kLanes, counters.size() - first));
        U32 c[4] = {};
        for (int i = 0; i < n; ++i) {
            for (int w = 0; w < 4; ++w) c[w][i] = counters[first + i][w];
        }
        philox4x32<Isa>(c, key);
        for (int i = 0; i < n; ++i) {
            for (int w = 0; w < 4; ++w) out[first + i][w] = c[w][i];
        }
    }
}

template <class Isa>
void normal_pairs_all(const sim::LaneStream& stream, std::uint32_t first_pixel, std::span<float> z0,
                      std::span<float> z1) {
    using U32 = typename Isa::U32;
    using F32 = typename Isa::F32;
    for (std::size_t first = 0; first < z0.size(); first += Isa::kLanes) {
        const int n = static_cast<int>(std::min<std::size_t>(Isa::kLanes, z0.size() - first));
        U32 w[4];
        first_block<Isa>(stream,
                         lane_index<Isa>() + (first_pixel + static_cast<std::uint32_t>(first)), w);
        F32 a, b;
        box_muller<Isa>(w[0], w[1], a, b);
        store_partial(z0.data() + first, a, n);
        store_partial(z1.data() + first, b, n);
    }
}

template <class Isa>
void poisson_all(const sim::LaneStream& stream, std::uint32_t first_pixel,
                 std::span<const double> means, std::span<double> out) {
    using U32 = typename Isa::U32;
    using F32 = typename Isa::F32;
    using F64 = typename Isa::F64;
    constexpr int kHalf = Isa::kLanes / 2;
    for (std::size_t first = 0; first < means.size(); first += Isa::kLanes) {
        const int n = static_cast<int>(std::min<std::size_t>(Isa::kLanes, means.size() - first));
        const std::uint32_t pixel = first_pixel + static_cast<std::uint32_t>(first);
        U32 w[4];
        first_block<Isa>(stream, lane_index<Isa>() + pixel, w);
        F32 z0, z1;
        box_muller<Isa>(w[0], w[1], z0, z1);
        // Two halves of doubles; lanes past the end have mean 0 (no draw).
        const int n0 = std::min(n, kHalf), n1 = n - n0;
        const F64 mean[2] = {load_partial<F64>(means.data() + first, n0),
                             n1 > 0 ? load_partial<F64>(means.data() + first + kHalf, n1) : F64{}};
        const F64 z[2] = {low_f64<Isa>(z0), high_f64<Isa>(z0)};
        const F64 u[2] = {uniform53<Isa>(Isa::low(w[2]), Isa::low(w[3])),
                          uniform53<Isa>(Isa::high(w[2]), Isa::high(w[3]))};
        F64 k[2];
        poisson<Isa>(mean, z, u, k);
        store_partial(out.data() + first, k[0], n0);
        if (n1 > 0) store_partial(out.data() + first + kHalf, k[1], n1);
    }
}

DEPTHSIM_LANES_ENTRY void philox(std::span<const std::array<std::uint32_t, 4>> c,
                                 const sim::RngKey& k, std::span<std::array<std::uint32_t, 4>> o) {
    philox_all<LevelIsa>(c, k, o);
}

DEPTHSIM_LANES_ENTRY void normal_pairs(const sim::LaneStream& s, std::uint32_t p,
                                       std::span<float> a, std::span<float> b) {
    normal_pairs_all<LevelIsa>(s, p, a, b);
}

DEPTHSIM_LANES_ENTRY void poisson_array(const sim::LaneStream& s, std::uint32_t p,
                                        std::span<const double> m, std::span<double> o) {
    poisson_all<LevelIsa>(s, p, m, o);
}
