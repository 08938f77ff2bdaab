// The pixel model's lane kernel (pixel_kernel.h), one function per SIMD level.

#include "sensors/pixel/pixel_kernel.h"

#include "sim/error.h"
#include "sim/rng_lanes_kernels.h"

#include <algorithm>

namespace depthsim::sensors::pixel_kernel {

namespace {

using sim::lanes::select;
using sim::lanes::splat;

// Half a vector of pixels (kLanes / 2 from `offset`, n of them valid; their normals z0, z1):
// the model of pixel_model.h, operation for operation as the scalar model computed it, with
// the shot noise of signal and dark charge drawn as one Poisson deviate of their summed mean
// (the sum of independent Poisson variables is Poisson).
template <class Isa>
void convert_half(const Constants& k, const sim::LaneStream& stream, const Run& run,
                  std::size_t offset, int n, typename Isa::F64 z0, typename Isa::F64 z1) {
    using F32h = typename Isa::F32h;
    using F64 = typename Isa::F64;
    namespace lanes = sim::lanes;
    const F64 zero = splat<F64>(0.0);
    const F64 signal = lanes::load_partial<F64>(run.signal_e.data() + offset, n);
    const F64 prnu =
        __builtin_convertvector(lanes::load_partial<F32h>(run.prnu.data() + offset, n), F64);
    F64 fixed_offset =
        __builtin_convertvector(lanes::load_partial<F32h>(run.dsnu.data() + offset, n), F64);
    fixed_offset =
        fixed_offset + (run.offset_e.empty()
                            ? zero
                            : __builtin_convertvector(
                                  lanes::load_partial<F32h>(run.offset_e.data() + offset, n), F64));
    const F64 signal_mean = prnu * select(signal < 0.0, zero, signal);
    const F64 collected_mean = signal_mean + k.dark_mean_e;
    const F64 full_well = splat<F64>(k.full_well_e);
    const F64 mean = (k.saturation ? select(full_well < collected_mean, full_well, collected_mean)
                                   : collected_mean) +
                     fixed_offset;
    if (!run.electrons_mean.empty()) {
        lanes::store_partial(run.electrons_mean.data() + offset,
                             __builtin_convertvector(mean, F32h), n);
    }
    F64 electrons = mean;
    if (k.noise) {
        const auto pixel = static_cast<std::uint32_t>(run.first + offset);
        F64 collected =
            k.shot_noise ? lanes::poisson<Isa>(stream, pixel, collected_mean, z0) : collected_mean;
        if (k.saturation) collected = select(full_well < collected, full_well, collected);
        electrons = collected + fixed_offset + k.read_noise_e * z1;
    }
    // Round half up, then clip to the ADC's range (NaN to 0).
    F64 dn = k.gain_dn_per_e * electrons + k.black_level_dn + 0.5;
    dn = select(dn > 0.0, dn, zero);
    dn = select(dn < k.max_dn, dn, splat<F64>(k.max_dn));
    lanes::store_partial(run.dn.data() + offset,
                         lanes::to_u32_exact<Isa>(lanes::floor_nonnegative<Isa>(dn)), n);
}

// One vector of pixels from `offset`, n <= kLanes of them valid: their normal pairs (when
// noise is on), then the model on each half.
template <class Isa>
void convert_vector(const Constants& k, const sim::LaneStream& stream, const Run& run,
                    std::size_t offset, int n) {
    using U32 = typename Isa::U32;
    using F32 = typename Isa::F32;
    namespace lanes = sim::lanes;
    constexpr int kHalf = Isa::kLanes / 2;
    F32 z0{}, z1{};
    if (k.noise) {
        U32 w[4];
        lanes::first_block<Isa>(
            stream, lanes::lane_index<Isa>() + static_cast<std::uint32_t>(run.first + offset), w);
        lanes::box_muller<Isa>(w[0], w[1], z0, z1);
    }
    convert_half<Isa>(k, stream, run, offset, std::min(n, kHalf), lanes::low_f64<Isa>(z0),
                      lanes::low_f64<Isa>(z1));
    if (n > kHalf) {
        convert_half<Isa>(k, stream, run, offset + kHalf, n - kHalf, lanes::high_f64<Isa>(z0),
                          lanes::high_f64<Isa>(z1));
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
