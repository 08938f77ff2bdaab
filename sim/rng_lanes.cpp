// The lane kernels of rng_lanes.h over arrays, one function per SIMD level.

#include "sim/rng_lanes.h"

#include "sim/error.h"
#include "sim/rng_lanes_kernels.h"

#include <algorithm>

namespace depthsim::sim {

namespace {

using lanes::IsaAvx2;
using lanes::IsaAvx512;
using lanes::IsaSse2;

template <class Isa>
void philox_all(std::span<const std::array<std::uint32_t, 4>> counters, const RngKey& key,
                std::span<std::array<std::uint32_t, 4>> out) {
    using U32 = typename Isa::U32;
    for (std::size_t first = 0; first < counters.size(); first += Isa::kLanes) {
        const int n = static_cast<int>(std::min<std::size_t>(Isa::kLanes, counters.size() - first));
        U32 c[4] = {};
        for (int i = 0; i < n; ++i) {
            for (int w = 0; w < 4; ++w) c[w][i] = counters[first + i][w];
        }
        lanes::philox4x32<Isa>(c, key);
        for (int i = 0; i < n; ++i) {
            for (int w = 0; w < 4; ++w) out[first + i][w] = c[w][i];
        }
    }
}

template <class Isa>
void normal_pairs_all(const LaneStream& stream, std::uint32_t first_pixel, std::span<float> z0,
                      std::span<float> z1) {
    using U32 = typename Isa::U32;
    using F32 = typename Isa::F32;
    for (std::size_t first = 0; first < z0.size(); first += Isa::kLanes) {
        const int n = static_cast<int>(std::min<std::size_t>(Isa::kLanes, z0.size() - first));
        U32 w[4];
        lanes::first_block<Isa>(
            stream, lanes::lane_index<Isa>() + (first_pixel + static_cast<std::uint32_t>(first)),
            w);
        F32 a, b;
        lanes::box_muller<Isa>(w[0], w[1], a, b);
        lanes::store_partial(z0.data() + first, a, n);
        lanes::store_partial(z1.data() + first, b, n);
    }
}

template <class Isa>
void poisson_all(const LaneStream& stream, std::uint32_t first_pixel, std::span<const double> means,
                 std::span<double> out) {
    using U32 = typename Isa::U32;
    using F32 = typename Isa::F32;
    using F64 = typename Isa::F64;
    constexpr int kHalf = Isa::kLanes / 2;
    for (std::size_t first = 0; first < means.size(); first += Isa::kLanes) {
        const int n = static_cast<int>(std::min<std::size_t>(Isa::kLanes, means.size() - first));
        const std::uint32_t pixel = first_pixel + static_cast<std::uint32_t>(first);
        U32 w[4];
        lanes::first_block<Isa>(stream, lanes::lane_index<Isa>() + pixel, w);
        F32 z0, z1;
        lanes::box_muller<Isa>(w[0], w[1], z0, z1);
        // Two halves of doubles; lanes past the end have mean 0 (no draw).
        const int n0 = std::min(n, kHalf), n1 = n - n0;
        const F64 mean[2] = {
            lanes::load_partial<F64>(means.data() + first, n0),
            n1 > 0 ? lanes::load_partial<F64>(means.data() + first + kHalf, n1) : F64{}};
        const F64 z[2] = {lanes::low_f64<Isa>(z0), lanes::high_f64<Isa>(z0)};
        const F64 u[2] = {lanes::uniform53<Isa>(Isa::low(w[2]), Isa::low(w[3])),
                          lanes::uniform53<Isa>(Isa::high(w[2]), Isa::high(w[3]))};
        F64 k[2];
        lanes::poisson<Isa>(mean, z, u, k);
        lanes::store_partial(out.data() + first, k[0], n0);
        if (n1 > 0) lanes::store_partial(out.data() + first + kHalf, k[1], n1);
    }
}

DEPTHSIM_LANES_ENTRY_SSE2 void philox_sse2(std::span<const std::array<std::uint32_t, 4>> c,
                                           const RngKey& k,
                                           std::span<std::array<std::uint32_t, 4>> o) {
    philox_all<IsaSse2>(c, k, o);
}
DEPTHSIM_LANES_ENTRY_AVX2 void philox_avx2(std::span<const std::array<std::uint32_t, 4>> c,
                                           const RngKey& k,
                                           std::span<std::array<std::uint32_t, 4>> o) {
    philox_all<IsaAvx2>(c, k, o);
}
DEPTHSIM_LANES_ENTRY_AVX512 void philox_avx512(std::span<const std::array<std::uint32_t, 4>> c,
                                               const RngKey& k,
                                               std::span<std::array<std::uint32_t, 4>> o) {
    philox_all<IsaAvx512>(c, k, o);
}

DEPTHSIM_LANES_ENTRY_SSE2 void normal_sse2(const LaneStream& s, std::uint32_t p, std::span<float> a,
                                           std::span<float> b) {
    normal_pairs_all<IsaSse2>(s, p, a, b);
}
DEPTHSIM_LANES_ENTRY_AVX2 void normal_avx2(const LaneStream& s, std::uint32_t p, std::span<float> a,
                                           std::span<float> b) {
    normal_pairs_all<IsaAvx2>(s, p, a, b);
}
DEPTHSIM_LANES_ENTRY_AVX512 void normal_avx512(const LaneStream& s, std::uint32_t p,
                                               std::span<float> a, std::span<float> b) {
    normal_pairs_all<IsaAvx512>(s, p, a, b);
}

DEPTHSIM_LANES_ENTRY_SSE2 void poisson_sse2(const LaneStream& s, std::uint32_t p,
                                            std::span<const double> m, std::span<double> o) {
    poisson_all<IsaSse2>(s, p, m, o);
}
DEPTHSIM_LANES_ENTRY_AVX2 void poisson_avx2(const LaneStream& s, std::uint32_t p,
                                            std::span<const double> m, std::span<double> o) {
    poisson_all<IsaAvx2>(s, p, m, o);
}
DEPTHSIM_LANES_ENTRY_AVX512 void poisson_avx512(const LaneStream& s, std::uint32_t p,
                                                std::span<const double> m, std::span<double> o) {
    poisson_all<IsaAvx512>(s, p, m, o);
}

}  // namespace

void philox4x32_lanes(SimdLevel level, std::span<const std::array<std::uint32_t, 4>> counters,
                      const RngKey& key, std::span<std::array<std::uint32_t, 4>> out) {
    DS_CHECK(counters.size() == out.size(), "{} counters, {} outputs", counters.size(), out.size());
    require_simd_level(level);
    switch (level) {
        case SimdLevel::kScalar:
            return philox_sse2(counters, key, out);
        case SimdLevel::kAvx2:
            return philox_avx2(counters, key, out);
        case SimdLevel::kAvx512:
            return philox_avx512(counters, key, out);
    }
}

void normal_pairs_lanes(SimdLevel level, const LaneStream& stream, std::uint32_t first_pixel,
                        std::span<float> z0, std::span<float> z1) {
    DS_CHECK(z0.size() == z1.size(), "{} and {} deviates", z0.size(), z1.size());
    require_simd_level(level);
    switch (level) {
        case SimdLevel::kScalar:
            return normal_sse2(stream, first_pixel, z0, z1);
        case SimdLevel::kAvx2:
            return normal_avx2(stream, first_pixel, z0, z1);
        case SimdLevel::kAvx512:
            return normal_avx512(stream, first_pixel, z0, z1);
    }
}

void poisson_lanes(SimdLevel level, const LaneStream& stream, std::uint32_t first_pixel,
                   std::span<const double> means, std::span<double> out) {
    DS_CHECK(means.size() == out.size(), "{} means, {} outputs", means.size(), out.size());
    require_simd_level(level);
    switch (level) {
        case SimdLevel::kScalar:
            return poisson_sse2(stream, first_pixel, means, out);
        case SimdLevel::kAvx2:
            return poisson_avx2(stream, first_pixel, means, out);
        case SimdLevel::kAvx512:
            return poisson_avx512(stream, first_pixel, means, out);
    }
}

double poisson_uniform(const LaneStream& stream, std::uint32_t pixel) {
    RandomSequence rng(stream.key, stream.frame, pixel, stream.sample);
    rng.skip_to(2);  // words 0 and 1 are the normal pair's
    return rng.uniform();
}

}  // namespace depthsim::sim
