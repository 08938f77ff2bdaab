// The pixel model's lane kernel (pixel_kernel.h), one function per SIMD level.

#include "sensors/pixel/pixel_kernel.h"

#include "sim/error.h"
#include "sim/rng_lanes_kernels.h"

#include <algorithm>

namespace depthsim::sensors::pixel_kernel {

namespace {

using sim::lanes::select;
using sim::lanes::splat;

// One vector of pixels from `offset` (n <= kLanes of them valid), doubles in two halves: the
// model of pixel_model.h, operation for operation as the scalar model computed it, with the
// shot noise of signal and dark charge drawn as one Poisson deviate of their summed mean (the
// sum of independent Poisson variables is Poisson). Lanes past the end compute on zeros.
template <class Isa>
void convert_vector(const Constants& k, const sim::LaneStream& stream, const Run& run,
                    std::size_t offset, int n) {
    using U32 = typename Isa::U32;
    using F32 = typename Isa::F32;
    using F32h = typename Isa::F32h;
    using F64 = typename Isa::F64;
    namespace lanes = sim::lanes;
    constexpr int kHalf = Isa::kLanes / 2;
    const int count[2] = {std::min(n, kHalf), std::max(n - kHalf, 0)};
    const F64 zero = splat<F64>(0.0);
    const F64 full_well = splat<F64>(k.full_well_e);
    const auto load = [&](const float* p, int h) {
        return count[h] == 0
                   ? zero
                   : __builtin_convertvector(
                         lanes::load_partial<F32h>(p + offset + h * kHalf, count[h]), F64);
    };
    F64 collected_mean[2], fixed_offset[2], electrons[2];
    for (int h = 0; h < 2; ++h) {
        const F64 signal = count[h] == 0 ? zero
                                         : lanes::load_partial<F64>(
                                               run.signal_e.data() + offset + h * kHalf, count[h]);
        fixed_offset[h] = load(run.dsnu.data(), h);
        fixed_offset[h] =
            fixed_offset[h] + (run.offset_e.empty() ? zero : load(run.offset_e.data(), h));
        const F64 signal_mean = load(run.prnu.data(), h) * select(signal < 0.0, zero, signal);
        collected_mean[h] = signal_mean + k.dark_mean_e;
        electrons[h] =
            (k.saturation ? select(full_well < collected_mean[h], full_well, collected_mean[h])
                          : collected_mean[h]) +
            fixed_offset[h];
        if (!run.electrons_mean.empty() && count[h] > 0) {
            lanes::store_partial(run.electrons_mean.data() + offset + h * kHalf,
                                 __builtin_convertvector(electrons[h], F32h), count[h]);
        }
    }
    if (k.noise) {
        U32 w[4];
        lanes::first_block<Isa>(
            stream, lanes::lane_index<Isa>() + static_cast<std::uint32_t>(run.first + offset), w);
        F32 z0, z1;
        lanes::box_muller<Isa>(w[0], w[1], z0, z1);
        const F64 shot_z[2] = {lanes::low_f64<Isa>(z0), lanes::high_f64<Isa>(z0)};
        const F64 read_z[2] = {lanes::low_f64<Isa>(z1), lanes::high_f64<Isa>(z1)};
        const F64 u[2] = {lanes::uniform53<Isa>(Isa::low(w[2]), Isa::low(w[3])),
                          lanes::uniform53<Isa>(Isa::high(w[2]), Isa::high(w[3]))};
        F64 collected[2] = {collected_mean[0], collected_mean[1]};
        if (k.shot_noise) lanes::poisson<Isa>(collected_mean, shot_z, u, collected);
        for (int h = 0; h < 2; ++h) {
            if (k.saturation)
                collected[h] = select(full_well < collected[h], full_well, collected[h]);
            electrons[h] = collected[h] + fixed_offset[h] + k.read_noise_e * read_z[h];
        }
    }
    for (int h = 0; h < 2; ++h) {
        if (count[h] == 0) continue;
        // Round half up, then clip to the ADC's range (NaN to 0).
        F64 dn = k.gain_dn_per_e * electrons[h] + k.black_level_dn + 0.5;
        dn = select(dn > 0.0, dn, zero);
        dn = select(dn < k.max_dn, dn, splat<F64>(k.max_dn));
        lanes::store_partial(run.dn.data() + offset + h * kHalf,
                             lanes::to_u32_exact<Isa>(lanes::floor_nonnegative<Isa>(dn)), count[h]);
    }
}

template <class Isa>
void convert_all(const Constants& k, const sim::LaneStream& stream, const Run& run) {
    const std::size_t n = run.signal_e.size();
    for (std::size_t offset = 0; offset < n; offset += Isa::kLanes) {
        convert_vector<Isa>(k, stream, run, offset,
                            static_cast<int>(std::min<std::size_t>(Isa::kLanes, n - offset)));
    }
}

DEPTHSIM_LANES_ENTRY_SSE2 void convert_sse2(const Constants& k, const sim::LaneStream& s,
                                            const Run& r) {
    convert_all<sim::lanes::IsaSse2>(k, s, r);
}
DEPTHSIM_LANES_ENTRY_AVX2 void convert_avx2(const Constants& k, const sim::LaneStream& s,
                                            const Run& r) {
    convert_all<sim::lanes::IsaAvx2>(k, s, r);
}
DEPTHSIM_LANES_ENTRY_AVX512 void convert_avx512(const Constants& k, const sim::LaneStream& s,
                                                const Run& r) {
    convert_all<sim::lanes::IsaAvx512>(k, s, r);
}

}  // namespace

void convert(sim::SimdLevel level, const Constants& constants, const sim::LaneStream& stream,
             const Run& run) {
    const std::size_t n = run.signal_e.size();
    DS_CHECK(run.prnu.size() == n && run.dsnu.size() == n && run.dn.size() == n &&
                 (run.offset_e.empty() || run.offset_e.size() == n) &&
                 (run.electrons_mean.empty() || run.electrons_mean.size() == n),
             "a run of {} pixels with {} gains, {} offsets, {} extra offsets, {} outputs", n,
             run.prnu.size(), run.dsnu.size(), run.offset_e.size(), run.dn.size());
    switch (level) {
        case sim::SimdLevel::kScalar:
            return convert_sse2(constants, stream, run);
        case sim::SimdLevel::kAvx2:
            return convert_avx2(constants, stream, run);
        case sim::SimdLevel::kAvx512:
            return convert_avx512(constants, stream, run);
    }
}

}  // namespace depthsim::sensors::pixel_kernel
