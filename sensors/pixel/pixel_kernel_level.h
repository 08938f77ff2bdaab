// The pixel model's lane kernel (sensors/pixel/pixel_kernel.h) for one SIMD level: a level
// part (sim/simd_lanes_levels.h), no include guard.

#ifndef DEPTHSIM_LANES_LEVEL_PART
#error "pixel_kernel_level.h is a level part: include it through sim/simd_lanes_levels.h"
#endif

#include "sim/rng_lanes_kernels.h"

// One vector of pixels from `offset` (n <= kLanes of them valid), doubles in two halves: the
// model of pixel_model.h, operation for operation as the scalar model computed it, with the
// shot noise of signal and dark charge drawn as one Poisson deviate of their summed mean (the
// sum of independent Poisson variables is Poisson). Lanes past the end compute on zeros.
template <class Isa>
void convert_vector(const pixel_kernel::Constants& k, const sim::LaneStream& stream,
                    const pixel_kernel::Run& run, std::size_t offset, int n) {
    using U32 = typename Isa::U32;
    using F32 = typename Isa::F32;
    using F32h = typename Isa::F32h;
    using F64 = typename Isa::F64;
    constexpr int kHalf = Isa::kLanes / 2;
    const int count[2] = {std::min(n, kHalf), std::max(n - kHalf, 0)};
    const F64 zero = splat<F64>(0.0);
    const F64 full_well = splat<F64>(k.full_well_e);
    const auto load = [&](const float* p, int h) {
        return count[h] == 0 ? zero
                             : __builtin_convertvector(
                                   load_partial<F32h>(p + offset + h * kHalf, count[h]), F64);
    };
    F64 collected_mean[2], fixed_offset[2], electrons[2];
    for (int h = 0; h < 2; ++h) {
        const F64 signal =
            count[h] == 0 ? zero
                          : load_partial<F64>(run.signal_e.data() + offset + h * kHalf, count[h]);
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
            store_partial(run.electrons_mean.data() + offset + h * kHalf,
                          __builtin_convertvector(electrons[h], F32h), count[h]);
        }
    }
    if (k.noise) {
        U32 w[4];
        first_block<Isa>(stream, lane_index<Isa>() + static_cast<std::uint32_t>(run.first + offset),
                         w);
        F32 z0, z1;
        box_muller<Isa>(w[0], w[1], z0, z1);
        const F64 shot_z[2] = {low_f64<Isa>(z0), high_f64<Isa>(z0)};
        const F64 read_z[2] = {low_f64<Isa>(z1), high_f64<Isa>(z1)};
        const F64 u[2] = {uniform53<Isa>(Isa::low(w[2]), Isa::low(w[3])),
                          uniform53<Isa>(Isa::high(w[2]), Isa::high(w[3]))};
        F64 collected[2] = {collected_mean[0], collected_mean[1]};
        if (k.shot_noise) poisson<Isa>(collected_mean, shot_z, u, collected);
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
        store_partial(run.dn.data() + offset + h * kHalf,
                      to_u32_exact<Isa>(floor_nonnegative<Isa>(dn)), count[h]);
    }
}

template <class Isa>
void convert_all(const pixel_kernel::Constants& k, const sim::LaneStream& stream,
                 const pixel_kernel::Run& run) {
    const std::size_t n = run.signal_e.size();
    for (std::size_t offset = 0; offset < n; offset += Isa::kLanes) {
        convert_vector<Isa>(k, stream, run, offset,
                            static_cast<int>(std::min<std::size_t>(Isa::kLanes, n - offset)));
    }
}

DEPTHSIM_LANES_ENTRY void convert(const pixel_kernel::Constants& k, const sim::LaneStream& s,
                                  const pixel_kernel::Run& r) {
    convert_all<LevelIsa>(k, s, r);
}
