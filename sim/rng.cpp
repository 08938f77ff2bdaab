#include "sim/rng.h"

#include "sim/log_gamma.h"
#include "sim/math.h"

#include <cmath>

namespace depthsim::sim {

namespace {

constexpr std::uint32_t kPhiloxM0 = 0xD2511F53u;
constexpr std::uint32_t kPhiloxM1 = 0xCD9E8D57u;
constexpr std::uint32_t kPhiloxW0 = 0x9E3779B9u;  // golden ratio
constexpr std::uint32_t kPhiloxW1 = 0xBB67AE85u;  // sqrt(3) - 1

inline void mulhilo(std::uint32_t a, std::uint32_t b, std::uint32_t& hi, std::uint32_t& lo) {
    const std::uint64_t product = static_cast<std::uint64_t>(a) * b;
    hi = static_cast<std::uint32_t>(product >> 32);
    lo = static_cast<std::uint32_t>(product);
}

}  // namespace

std::array<std::uint32_t, 4> philox4x32(std::array<std::uint32_t, 4> c,
                                        std::array<std::uint32_t, 2> k) {
    for (int round = 0; round < 10; ++round) {
        std::uint32_t hi0, lo0, hi1, lo1;
        mulhilo(kPhiloxM0, c[0], hi0, lo0);
        mulhilo(kPhiloxM1, c[2], hi1, lo1);
        c = {hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0};
        k[0] += kPhiloxW0;
        k[1] += kPhiloxW1;
    }
    return c;
}

RngKey rng_key(std::uint64_t seed, std::uint32_t sensor, RngPurpose purpose) {
    const auto mixed =
        philox4x32({static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    sensor, static_cast<std::uint32_t>(purpose)},
                   {0x6A09E667u, 0x3C6EF372u});
    return RngKey{{mixed[0], mixed[1]}};
}

// Key: the seed mixed with (sensor, purpose). Counter: (pixel, sample, frame,
// block), with 4 dimensions per block.
RandomSequence::RandomSequence(std::uint64_t seed, std::uint32_t frame, std::uint32_t sensor,
                               RngPurpose purpose, std::uint32_t pixel, std::uint32_t sample)
    : RandomSequence(rng_key(seed, sensor, purpose), frame, pixel, sample) {}

RandomSequence::RandomSequence(const RngKey& key, std::uint32_t frame, std::uint32_t pixel,
                               std::uint32_t sample)
    : m_key(key.words), m_counter{pixel, sample, frame, 0u} {}

void RandomSequence::refill() {
    m_block = philox4x32(m_counter, m_key);
    ++m_counter[3];
    m_used = 0;
}

void RandomSequence::skip_to(std::uint32_t dimension) {
    // Each block holds 4 words; a dimension is one word.
    m_counter[3] = dimension / 4;
    m_used = 4;
    const std::uint32_t within = dimension % 4;
    for (std::uint32_t i = 0; i < within; ++i) next_word();
}

double RandomSequence::uniform32() { return static_cast<double>(next_word()) * 0x1.0p-32; }

double RandomSequence::normal() {
    // Box–Muller; 1 - u keeps the logarithm's argument in (0, 1].
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

std::uint64_t RandomSequence::poisson(double mean) {
    if (!(mean > 0.0)) return 0;
    if (mean < 10.0) {
        // Inversion by sequential search (Devroye 1986, X.3.3).
        const double u = uniform();
        double p = std::exp(-mean);
        double cdf = p;
        std::uint64_t k = 0;
        while (u > cdf && k < 1000) {
            ++k;
            p *= mean / static_cast<double>(k);
            cdf += p;
        }
        return k;
    }
    // PTRS: W. Hörmann, "The transformed rejection method for generating Poisson
    // random variables", Insurance: Mathematics and Economics 12 (1993).
    const double slam = std::sqrt(mean);
    const double loglam = std::log(mean);
    const double b = 0.931 + 2.53 * slam;
    const double a = -0.059 + 0.02483 * b;
    const double inv_alpha = 1.1239 + 1.1328 / (b - 3.4);
    const double vr = 0.9277 - 3.6224 / (b - 2.0);
    for (;;) {
        const double u = uniform() - 0.5;
        const double v = uniform();
        const double us = 0.5 - std::fabs(u);
        const double k = std::floor((2.0 * a / us + b) * u + mean + 0.43);
        if (us >= 0.07 && v <= vr) return static_cast<std::uint64_t>(k);
        if (k < 0.0 || (us < 0.013 && v > us)) continue;
        if (std::log(v) + std::log(inv_alpha) - std::log(a / (us * us) + b) <=
            -mean + k * loglam - log_gamma(k + 1.0)) {
            return static_cast<std::uint64_t>(k);
        }
    }
}

}  // namespace depthsim::sim
