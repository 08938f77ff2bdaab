#include "sim/sampler.h"

#include "sim/error.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace depthsim::sim {

namespace {

// MurmurHash3's 64-bit finaliser (pbrt-v4's MixBits).
constexpr std::uint64_t mix64(std::uint64_t v) {
    v ^= v >> 31;
    v *= 0x7fb5d329728ea185ull;
    v ^= v >> 27;
    v *= 0x81dadef4bc2dd44dull;
    v ^= v >> 33;
    return v;
}

constexpr std::uint64_t hash2(std::uint64_t a, std::uint64_t b) {
    return mix64(a ^ (mix64(b) + 0x9e3779b97f4a7c15ull + (a << 6) + (a >> 2)));
}

constexpr std::uint32_t reverse_bits(std::uint32_t v) {
    v = __builtin_bswap32(v);
    v = ((v >> 4) & 0x0F0F0F0Fu) | ((v & 0x0F0F0F0Fu) << 4);
    v = ((v >> 2) & 0x33333333u) | ((v & 0x33333333u) << 2);
    return ((v >> 1) & 0x55555555u) | ((v & 0x55555555u) << 1);
}

// The generator matrix of Sobol's second dimension (primitive polynomial x + 1, all
// direction numbers m_k = 1): column k is v_k = v_{k-1} ^ (v_{k-1} >> 1). The first
// dimension's is the identity in reversed bit order (van der Corput). Both are used
// bit-reversed, as the scramble below wants them: the first is then the index itself,
// the second is tabulated a byte at a time (table[b][x] is the XOR of the reversed
// columns 8 b ... 8 b + 7 that the bits of x select).
struct SecondSobolMatrix {
    std::array<std::array<std::uint32_t, 256>, 4> table{};
    constexpr SecondSobolMatrix() {
        std::array<std::uint32_t, 32> column{};
        column[0] = 0x80000000u;
        for (int k = 1; k < 32; ++k) column[k] = column[k - 1] ^ (column[k - 1] >> 1);
        for (int b = 0; b < 4; ++b) {
            for (int x = 0; x < 256; ++x) {
                std::uint32_t v = 0;
                for (int k = 0; k < 8; ++k) {
                    if ((x >> k) & 1)
                        v ^= reverse_bits(column[static_cast<std::size_t>(8 * b + k)]);
                }
                table[static_cast<std::size_t>(b)][static_cast<std::size_t>(x)] = v;
            }
        }
    }
};
constexpr SecondSobolMatrix kSobol1;

// Sobol's first and second dimension at index a, bit-reversed.
std::uint32_t sobol0_reversed(std::uint32_t a) { return a; }

std::uint32_t sobol1_reversed(std::uint32_t a) {
    return kSobol1.table[0][a & 0xFFu] ^ kSobol1.table[1][(a >> 8) & 0xFFu] ^
           kSobol1.table[2][(a >> 16) & 0xFFu] ^ kSobol1.table[3][a >> 24];
}

// An approximation of Owen's nested uniform scrambling by a hash that only ever
// flips a bit as a function of the bits above it (Laine & Karras 2011, with Vegdahl's
// constants; pbrt-v4's FastOwenScrambler), applied to a bit-reversed value `r`: in
// reversed order, output bit k depends only on input bits 0..k, which is what nested
// scrambling is. Returns the scrambled value in its natural bit order.
std::uint32_t owen_scramble_reversed(std::uint32_t r, std::uint32_t seed) {
    r ^= r * 0x3d20adeau;
    r += seed;
    r *= (seed >> 16) | 1u;
    r ^= r * 0x05526c56u;
    r ^= r * 0x53a22864u;
    return reverse_bits(r);
}

// Owen-scrambled Sobol' points at index a: the first dimension, and the pair.
double sobol_value(std::uint32_t a, std::uint32_t seed) {
    return static_cast<double>(owen_scramble_reversed(sobol0_reversed(a), seed)) * 0x1.0p-32;
}

std::array<double, 2> sobol_pair(std::uint32_t a, std::uint64_t seeds) {
    return {static_cast<double>(
                owen_scramble_reversed(sobol0_reversed(a), static_cast<std::uint32_t>(seeds))) *
                0x1.0p-32,
            static_cast<double>(owen_scramble_reversed(sobol1_reversed(a),
                                                       static_cast<std::uint32_t>(seeds >> 32))) *
                0x1.0p-32};
}

double to_unit(std::uint32_t v) { return static_cast<double>(v) * 0x1.0p-32; }

// Element i of a random permutation of 0..n-1 chosen by p (Kensler, "Correlated
// multi-jittered sampling", 2013: a hash on the next power of two, cycle-walked).
std::uint32_t permutation_element(std::uint32_t i, std::uint32_t n, std::uint32_t p) {
    if (n <= 1) return 0;
    std::uint32_t w = n - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    do {
        i ^= p;
        i *= 0xe170893du;
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i *= 0x0929eb3fu;
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i *= 1u | p >> 27;
        i *= 0x6935fa69u;
        i ^= (i & w) >> 11;
        i *= 0x74dcb303u;
        i ^= (i & w) >> 2;
        i *= 0x9e501cc3u;
        i ^= (i & w) >> 2;
        i *= 0xc860a3dfu;
        i &= w;
        i ^= i >> 5;
    } while (i >= n);
    return (i + p) % n;
}

std::uint64_t morton2(std::uint32_t x, std::uint32_t y) {
    const auto spread = [](std::uint64_t v) {
        v &= 0xFFFFFFFFull;
        v = (v | (v << 16)) & 0x0000FFFF0000FFFFull;
        v = (v | (v << 8)) & 0x00FF00FF00FF00FFull;
        v = (v | (v << 4)) & 0x0F0F0F0F0F0F0F0Full;
        v = (v | (v << 2)) & 0x3333333333333333ull;
        v = (v | (v << 1)) & 0x5555555555555555ull;
        return v;
    };
    return spread(x) | (spread(y) << 1);
}

// All 24 permutations of the four base-4 digits.
constexpr std::uint8_t kDigitPermutations[24][4] = {
    {0, 1, 2, 3}, {0, 1, 3, 2}, {0, 2, 1, 3}, {0, 2, 3, 1}, {0, 3, 2, 1}, {0, 3, 1, 2},
    {1, 0, 2, 3}, {1, 0, 3, 2}, {1, 2, 0, 3}, {1, 2, 3, 0}, {1, 3, 2, 0}, {1, 3, 0, 2},
    {2, 1, 0, 3}, {2, 1, 3, 0}, {2, 0, 1, 3}, {2, 0, 3, 1}, {2, 3, 0, 1}, {2, 3, 1, 0},
    {3, 1, 2, 0}, {3, 1, 0, 2}, {3, 2, 1, 0}, {3, 2, 0, 1}, {3, 0, 2, 1}, {3, 0, 1, 2}};

// The Sobol' index of a Morton index in one dimension: every base-4 digit is
// permuted by a permutation chosen by the digits above it (so the pixels' blocks and
// the samples within them are shuffled hierarchically), the last base-2 digit of an
// odd power of two by a flip (pbrt-v4's ZSobolSampler::GetSampleIndex).
std::uint64_t zsobol_index(std::uint64_t morton, int base4_digits, int log2_spp,
                           std::uint64_t dimension_hash) {
    const bool odd = (log2_spp & 1) != 0;
    const int last = odd ? 1 : 0;
    std::uint64_t index = 0;
    for (int i = base4_digits - 1; i >= last; --i) {
        const int shift = 2 * i - (odd ? 1 : 0);
        const auto digit = static_cast<unsigned>((morton >> shift) & 3u);
        const std::uint64_t higher = morton >> (shift + 2);
        // Half of mix64 (one multiply-xorshift round more would not change the nets:
        // any choice of permutations keeps them; it only decorrelates the pixels).
        std::uint64_t h = (higher ^ dimension_hash) * 0x7fb5d329728ea185ull;
        h ^= h >> 29;
        h *= 0x81dadef4bc2dd44dull;
        const auto p = static_cast<unsigned>((h >> 40) % 24u);
        index |= static_cast<std::uint64_t>(kDigitPermutations[p][digit]) << shift;
    }
    if (odd) {
        index |= (morton & 1u) ^ (mix64((morton >> 1) ^ dimension_hash) & 1u);
    }
    return index;
}

// The scramble seeds of a Sobol' index: bits above 32 (which the 32-bit generator
// matrices cannot see) go into the seed, so no two indices share their points.
std::uint64_t fold_high_bits(std::uint64_t index, std::uint64_t hash) {
    return (index >> 32) == 0 ? hash : hash2(hash, index >> 32);
}

int log2_ceil(int n) {
    int k = 0;
    while ((1 << k) < n) ++k;
    return k;
}

}  // namespace

std::string_view sampler_name(SamplerKind kind) {
    switch (kind) {
        case SamplerKind::kIndependent:
            return "independent";
        case SamplerKind::kStratified:
            return "stratified";
        case SamplerKind::kSobol:
            return "sobol";
        case SamplerKind::kZSobol:
            return "zsobol";
    }
    return "?";
}

bool parse_sampler(std::string_view name, SamplerKind& kind) {
    for (SamplerKind k : {SamplerKind::kIndependent, SamplerKind::kStratified, SamplerKind::kSobol,
                          SamplerKind::kZSobol}) {
        if (sampler_name(k) == name) {
            kind = k;
            return true;
        }
    }
    return false;
}

Sampler::Sampler(SamplerKind kind, std::uint64_t seed, std::uint32_t frame, std::uint32_t sensor,
                 int width, int height, int samples_per_pixel)
    : m_kind(kind),
      m_seed(hash2(hash2(seed, frame), sensor)),
      m_rng_seed(seed),
      m_frame(frame),
      m_sensor(sensor),
      m_width(width),
      m_spp(samples_per_pixel) {
    DS_CHECK(width >= 1 && height >= 1 && samples_per_pixel >= 1, "{} x {}, {} samples", width,
             height, samples_per_pixel);
    m_log2_spp = log2_ceil(samples_per_pixel);
    m_base4_digits = log2_ceil(std::max(width, height)) + (m_log2_spp + 1) / 2;
    for (std::uint32_t d = 0; d < kHashedDimensions; ++d) m_dimension_hash[d] = hash2(m_seed, d);
}

SampleSequence Sampler::sequence(int x, int y, int sample) const {
    return SampleSequence(*this, x, y, sample);
}

SampleSequence::SampleSequence(const Sampler& sampler, int x, int y, int sample)
    : m_sampler(&sampler),
      m_pixel(static_cast<std::uint32_t>(static_cast<std::size_t>(y) * sampler.m_width + x)),
      m_sample(static_cast<std::uint32_t>(sample)) {
    m_pixel_key = sampler.m_kind == SamplerKind::kZSobol
                      ? (morton2(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y))
                         << sampler.m_log2_spp) |
                            m_sample
                      : m_pixel;
}

std::uint64_t SampleSequence::seed_hash(std::uint32_t dimension) const {
    return dimension < Sampler::kHashedDimensions ? m_sampler->m_dimension_hash[dimension]
                                                  : hash2(m_sampler->m_seed, dimension);
}

std::uint64_t SampleSequence::dimension_hash(std::uint32_t dimension) const {
    // zsobol scrambles every pixel alike (its index does the rest); the others
    // scramble each pixel on its own.
    return m_sampler->m_kind == SamplerKind::kZSobol ? seed_hash(dimension)
                                                     : hash2(seed_hash(dimension), m_pixel);
}

double SampleSequence::get1d() {
    const Sampler& s = *m_sampler;
    const std::uint32_t dimension = m_dimension++;
    switch (s.m_kind) {
        case SamplerKind::kIndependent: {
            RandomSequence rng(s.m_rng_seed, s.m_frame, s.m_sensor, RngPurpose::kPixelSamples,
                               m_pixel, m_sample);
            rng.skip_to(2 * dimension);
            return rng.uniform();
        }
        case SamplerKind::kStratified: {
            const std::uint64_t h = dimension_hash(dimension);
            const std::uint32_t stratum = permutation_element(
                m_sample, static_cast<std::uint32_t>(s.m_spp), static_cast<std::uint32_t>(h));
            const double jitter = to_unit(static_cast<std::uint32_t>(hash2(h, m_sample) >> 32));
            return (stratum + jitter) / s.m_spp;
        }
        case SamplerKind::kSobol: {
            const std::uint64_t h = dimension_hash(dimension);
            const std::uint32_t index =
                permutation_element(m_sample, static_cast<std::uint32_t>(1u << s.m_log2_spp),
                                    static_cast<std::uint32_t>(h));
            return sobol_value(index, static_cast<std::uint32_t>(h >> 32));
        }
        case SamplerKind::kZSobol: {
            const std::uint64_t h = dimension_hash(dimension);
            const std::uint64_t index =
                zsobol_index(m_pixel_key, s.m_base4_digits, s.m_log2_spp, h);
            const std::uint64_t seed = fold_high_bits(index, h);
            return sobol_value(static_cast<std::uint32_t>(index),
                               static_cast<std::uint32_t>(seed >> 32));
        }
    }
    return 0.0;
}

std::array<double, 2> SampleSequence::get2d() {
    const Sampler& s = *m_sampler;
    const std::uint32_t dimension = m_dimension;
    m_dimension += 2;
    switch (s.m_kind) {
        case SamplerKind::kZSobol: {
            const std::uint64_t h = dimension_hash(dimension);
            const std::uint64_t index =
                zsobol_index(m_pixel_key, s.m_base4_digits, s.m_log2_spp, h);
            const std::uint64_t seed = fold_high_bits(index, h);
            return sobol_pair(static_cast<std::uint32_t>(index), seed);
        }
        default:
            return draw2d_among(dimension, m_sample, static_cast<std::uint32_t>(s.m_spp));
    }
}

std::array<double, 2> SampleSequence::draw2d_among(std::uint32_t dimension, std::uint32_t sample,
                                                   std::uint32_t count) const {
    const Sampler& s = *m_sampler;
    if (s.m_kind == SamplerKind::kStratified) {
        const std::uint64_t h = dimension_hash(dimension);
        auto nx = static_cast<std::uint32_t>(std::sqrt(static_cast<double>(count)));
        while (count % nx != 0) --nx;
        const std::uint32_t ny = count / nx;
        const std::uint32_t cell =
            permutation_element(sample, count, static_cast<std::uint32_t>(h));
        const std::uint64_t jitter = hash2(h, sample);
        return {(cell % nx + to_unit(static_cast<std::uint32_t>(jitter))) / nx,
                (cell / nx + to_unit(static_cast<std::uint32_t>(jitter >> 32))) / ny};
    }
    if (s.m_kind == SamplerKind::kIndependent) {
        RandomSequence rng(s.m_rng_seed, s.m_frame, s.m_sensor, RngPurpose::kPixelSamples, m_pixel,
                           sample);
        rng.skip_to(2 * dimension);
        const double u = rng.uniform();
        return {u, rng.uniform()};
    }
    // sobol, and zsobol's symmetric pairs: the padded Owen-scrambled (0,2)-sequence of
    // this pixel, its first `count` points in a per-dimension order.
    const std::uint64_t ph = hash2(seed_hash(dimension), m_pixel);
    const std::uint32_t index = permutation_element(
        sample, 1u << log2_ceil(static_cast<int>(count)), static_cast<std::uint32_t>(ph));
    const std::uint64_t seed = mix64(ph);
    return sobol_pair(index, seed);
}

std::array<double, 2> SampleSequence::get2d_symmetric() {
    const Sampler& s = *m_sampler;
    if (s.m_kind == SamplerKind::kIndependent) return get2d();
    const std::uint32_t dimension = m_dimension;
    m_dimension += 2;
    const auto spp = static_cast<std::uint32_t>(s.m_spp);
    const std::uint32_t base = spp - spp / 2;  // the unmirrored points
    if (m_sample < base) return draw2d_among(dimension, m_sample, base);
    const auto p = draw2d_among(dimension, m_sample - base, base);
    // The reflection through the centre; 1 - u can be 1 only if u was 0.
    return {std::min(1.0 - p[0], 0x1.fffffffffffffp-1), std::min(1.0 - p[1], 0x1.fffffffffffffp-1)};
}

}  // namespace depthsim::sim
