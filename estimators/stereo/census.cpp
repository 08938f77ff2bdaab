// Census transform and Hamming costs (see census.h).

#include "estimators/stereo/census.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <immintrin.h>
#include <tbb/blocked_range.h>

#include <algorithm>

namespace depthsim::estimators::stereo {

namespace {

// The image with `rx` columns and `ry` rows of its border repeated on each side, so the
// window loops need no clamping.
void pad_image(const GreyImage& image, int rx, int ry, std::vector<float>& out) {
    const int pw = image.width + 2 * rx, ph = image.height + 2 * ry;
    out.resize(static_cast<std::size_t>(pw) * ph);
    for (int y = 0; y < ph; ++y) {
        const int sy = std::clamp(y - ry, 0, image.height - 1);
        for (int x = 0; x < pw; ++x) {
            out[static_cast<std::size_t>(y) * pw + x] =
                image.at(std::clamp(x - rx, 0, image.width - 1), sy);
        }
    }
}

// Popcount by bit slicing (Hacker's Delight 5-1) instead of std::popcount: the x86-64 baseline
// has no POPCNT instruction, and this form vectorises over the disparities with SSE2.
inline std::uint16_t popcount64(std::uint64_t v) {
    v = v - ((v >> 1) & 0x5555555555555555ull);
    v = (v & 0x3333333333333333ull) + ((v >> 2) & 0x3333333333333333ull);
    v = (v + (v >> 4)) & 0x0F0F0F0F0F0F0F0Full;
    v += v >> 8;
    v += v >> 16;
    v += v >> 32;
    return static_cast<std::uint16_t>(v & 0x7F);
}

// One row of Hamming costs; where x - d < 0 the right image's first column is used.
void hamming_row_scalar(const std::uint64_t* l, const std::uint64_t* r, int w, int nd,
                        std::uint16_t* out, std::size_t stride) {
    for (int x = 0; x < w; ++x) {
        std::uint16_t* c = out + static_cast<std::size_t>(x) * stride;
        const int direct = std::min(nd, x + 1);
        for (int d = 0; d < direct; ++d) c[d] = popcount64(l[x] ^ r[x - d]);
        const std::uint16_t edge = popcount64(l[x] ^ r[0]);
        for (int d = direct; d < nd; ++d) c[d] = edge;
    }
}

// The same with the POPCNT instruction (1 per cycle), for the AVX2 level.
DEPTHSIM_TARGET_AVX2 void hamming_row_avx2(const std::uint64_t* l, const std::uint64_t* r, int w,
                                           int nd, std::uint16_t* out, std::size_t stride) {
    for (int x = 0; x < w; ++x) {
        std::uint16_t* c = out + static_cast<std::size_t>(x) * stride;
        const int direct = std::min(nd, x + 1);
        const std::uint64_t lx = l[x];
        for (int d = 0; d < direct; ++d)
            c[d] = static_cast<std::uint16_t>(__builtin_popcountll(lx ^ r[x - d]));
        const auto edge = static_cast<std::uint16_t>(__builtin_popcountll(lx ^ r[0]));
        for (int d = direct; d < nd; ++d) c[d] = edge;
    }
}

// Row y of the census transform of the padded image `pad` (pw wide), in `first` and `rest`
// (w each, scratch). The first 32 neighbours go into `first`, the rest into `rest`, 32-bit
// lanes that vectorise with the float comparisons (inlined into census_row_scalar and
// census_row_avx2, compiled for their levels: exact comparisons, the same bits); joined, the
// first neighbour is bit n - 1.
__attribute__((always_inline)) inline void census_row(const float* pad, int pw, int w, int rx,
                                                      int ry, int n, int y, std::uint32_t* first,
                                                      std::uint32_t* rest, std::uint64_t* out) {
    std::fill(first, first + w, 0u);
    std::fill(rest, rest + w, 0u);
    const float* centre = pad + static_cast<std::size_t>(y + ry) * pw + rx;
    int bit = 0;
    for (int j = -ry; j <= ry; ++j) {
        for (int i = -rx; i <= rx; ++i) {
            if (i == 0 && j == 0) continue;
            const float* nb = pad + static_cast<std::size_t>(y + ry + j) * pw + rx + i;
            std::uint32_t* bits = bit < 32 ? first : rest;
            for (int x = 0; x < w; ++x) bits[x] = (bits[x] << 1) | (nb[x] < centre[x] ? 1u : 0u);
            ++bit;
        }
    }
    for (int x = 0; x < w; ++x) {
        out[x] = n > 32 ? (static_cast<std::uint64_t>(first[x]) << (n - 32)) | rest[x] : first[x];
    }
}

void census_row_scalar(const float* pad, int pw, int w, int rx, int ry, int n, int y,
                       std::uint32_t* first, std::uint32_t* rest, std::uint64_t* out) {
    census_row(pad, pw, w, rx, ry, n, y, first, rest, out);
}

DEPTHSIM_TARGET_AVX2 void census_row_avx2(const float* pad, int pw, int w, int rx, int ry, int n,
                                          int y, std::uint32_t* first, std::uint32_t* rest,
                                          std::uint64_t* out) {
    census_row(pad, pw, w, rx, ry, n, y, first, rest, out);
}

// GCC 12's AVX-512 headers trip its own uninitialised-value warnings (the "undefined"
// pass-through operand of the unmasked intrinsics).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// census_row with AVX-512, 16 pixels at a time with their codes in registers (one pass over
// the window per block instead of one pass over the row per neighbour), the neighbours in
// groups of 8 whose bits are gathered independently (short dependency chains) and then
// placed: the same comparisons at the same bit positions, so the same codes.
DEPTHSIM_TARGET_AVX512 void census_row_avx512(const float* pad, int pw, int w, int rx, int ry,
                                              int n, int y, std::uint64_t* out) {
    std::ptrdiff_t offset[kMaxCensusBits];  // neighbour b at centre + offset[b], row-major
    int b = 0;
    for (int j = -ry; j <= ry; ++j) {
        for (int i = -rx; i <= rx; ++i) {
            if (i != 0 || j != 0) offset[b++] = static_cast<std::ptrdiff_t>(j) * pw + i;
        }
    }
    const int in_first = std::min(n, 32);  // neighbours 0 .. 31 in the first word, the rest after
    const __m512i one = _mm512_set1_epi32(1);
    const float* centre = pad + static_cast<std::size_t>(y + ry) * pw + rx;
    for (int x0 = 0; x0 < w; x0 += 16) {
        const __mmask16 inside =
            static_cast<__mmask16>(w - x0 >= 16 ? 0xffff : (1u << (w - x0)) - 1);
        const float* at = centre + x0;
        const __m512 c = _mm512_maskz_loadu_ps(inside, at);
        __m512i first = _mm512_setzero_si512(), rest = _mm512_setzero_si512();
        for (int g0 = 0; g0 < n; g0 += 8) {  // a group never straddles bit 32
            const int g1 = std::min(g0 + 8, n);
            __m512i v = _mm512_setzero_si512();  // neighbour k at bit g1 - 1 - k
            for (int k = g0; k < g1; ++k) {
                const __m512 neighbour = inside == 0xffff
                                             ? _mm512_loadu_ps(at + offset[k])
                                             : _mm512_maskz_loadu_ps(inside, at + offset[k]);
                const __mmask16 less = _mm512_cmp_ps_mask(neighbour, c, _CMP_LT_OQ);
                const __m512i shifted = _mm512_slli_epi32(v, 1);
                v = _mm512_mask_or_epi32(shifted, less, shifted, one);
            }
            // As the scalar loop leaves them: neighbour k < 32 at bit in_first - 1 - k of the
            // first word, k >= 32 at bit n - 1 - k of the second.
            if (g0 < 32) {
                first =
                    _mm512_or_si512(first, _mm512_sll_epi32(v, _mm_cvtsi32_si128(in_first - g1)));
            } else {
                rest = _mm512_or_si512(rest, _mm512_sll_epi32(v, _mm_cvtsi32_si128(n - g1)));
            }
        }
        const int high = n > 32 ? n - 32 : 0;
        for (int h = 0; h < 2; ++h) {
            const int count = std::clamp(w - x0 - 8 * h, 0, 8);
            if (count == 0) break;
            const __m512i f = _mm512_cvtepu32_epi64(h == 0 ? _mm512_castsi512_si256(first)
                                                           : _mm512_extracti64x4_epi64(first, 1));
            const __m512i r = _mm512_cvtepu32_epi64(h == 0 ? _mm512_castsi512_si256(rest)
                                                           : _mm512_extracti64x4_epi64(rest, 1));
            const __m512i code =
                n > 32 ? _mm512_or_si512(_mm512_sll_epi64(f, _mm_cvtsi32_si128(high)), r) : f;
            _mm512_mask_storeu_epi64(out + x0 + 8 * h, static_cast<__mmask8>((1u << count) - 1),
                                     code);
        }
    }
}

// The same, 8 disparities per AVX-512 VPOPCNTQ (32 per store): with the right row reversed
// (rr[i] = r[w - 1 - i]), r[x - d] = rr[w - 1 - x + d] is unit-stride in d.
DEPTHSIM_TARGET_AVX512 void hamming_row_avx512(const std::uint64_t* l, const std::uint64_t* r,
                                               int w, int nd, std::uint16_t* out,
                                               std::size_t stride, std::uint64_t* reversed) {
    for (int i = 0; i < w; ++i) reversed[i] = r[w - 1 - i];
    // Word 0 of each 64-bit lane of the first source, then of the second (lanes 0-15).
    const __m512i words = _mm512_set_epi16(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 60, 56,
                                           52, 48, 44, 40, 36, 32, 28, 24, 20, 16, 12, 8, 4, 0);
    for (int x = 0; x < w; ++x) {
        std::uint16_t* c = out + static_cast<std::size_t>(x) * stride;
        const int direct = std::min(nd, x + 1);
        const std::uint64_t lx = l[x];
        const __m512i lv = _mm512_set1_epi64(static_cast<long long>(lx));
        const std::uint64_t* rr = reversed + (w - 1 - x);
        int d = 0;
        // 32 at a time: the 4 vectors' counts (word 0 of each 64-bit lane) packed into one.
        for (; d + 32 <= direct; d += 32) {
            __m512i count[4];
            for (int q = 0; q < 4; ++q) {
                count[q] =
                    _mm512_popcnt_epi64(_mm512_xor_si512(lv, _mm512_loadu_si512(rr + d + 8 * q)));
            }
            const __m512i pair01 = _mm512_permutex2var_epi16(count[0], words, count[1]);
            const __m512i pair23 = _mm512_permutex2var_epi16(count[2], words, count[3]);
            _mm512_storeu_si512(c + d,
                                _mm512_inserti64x4(pair01, _mm512_castsi512_si256(pair23), 1));
        }
        for (; d + 8 <= direct; d += 8) {
            const __m512i v = _mm512_xor_si512(lv, _mm512_loadu_si512(rr + d));
            _mm_storeu_si128(reinterpret_cast<__m128i*>(c + d),
                             _mm512_cvtepi64_epi16(_mm512_popcnt_epi64(v)));
        }
        for (; d < direct; ++d) c[d] = static_cast<std::uint16_t>(__builtin_popcountll(lx ^ rr[d]));
        const auto edge = static_cast<std::uint16_t>(__builtin_popcountll(lx ^ r[0]));
        for (d = direct; d < nd; ++d) c[d] = edge;
    }
}
#pragma GCC diagnostic pop

}  // namespace

std::vector<std::uint64_t> census_transform(const GreyImage& image, int window_width,
                                            int window_height, sim::SimdLevel level) {
    std::vector<std::uint64_t> out;
    std::vector<float> padded;
    census_transform(image, window_width, window_height, out, padded, level);
    return out;
}

void census_transform(const GreyImage& image, int window_width, int window_height,
                      std::vector<std::uint64_t>& out, std::vector<float>& pad,
                      sim::SimdLevel level) {
    DS_CHECK(window_width % 2 == 1 && window_height % 2 == 1 &&
                 window_width * window_height - 1 <= kMaxCensusBits,
             "census window {}x{}", window_width, window_height);
    const int w = image.width, h = image.height;
    const int rx = window_width / 2, ry = window_height / 2;
    const int pw = w + 2 * rx;
    const int n = window_width * window_height - 1;
    pad_image(image, rx, ry, pad);
    out.resize(static_cast<std::size_t>(w) * h);
    sim::require_simd_level(level);
    sim::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
        std::vector<std::uint32_t> first(w), rest(w);
        for (int y = rows.begin(); y != rows.end(); ++y) {
            std::uint64_t* codes = out.data() + static_cast<std::size_t>(y) * w;
            switch (level) {
                case sim::SimdLevel::kAvx512:
                    census_row_avx512(pad.data(), pw, w, rx, ry, n, y, codes);
                    break;
                case sim::SimdLevel::kAvx2:
                    census_row_avx2(pad.data(), pw, w, rx, ry, n, y, first.data(), rest.data(),
                                    codes);
                    break;
                case sim::SimdLevel::kScalar:
                    census_row_scalar(pad.data(), pw, w, rx, ry, n, y, first.data(), rest.data(),
                                      codes);
                    break;
            }
        }
    });
}

void census_cost_row(const std::uint64_t* left_codes, const std::uint64_t* right_codes, int width,
                     int disparities, std::uint16_t* out, std::size_t stride,
                     sim::SimdLevel level) {
    switch (level) {
        case sim::SimdLevel::kAvx512: {
            thread_local std::vector<std::uint64_t> reversed;  // no allocation per row
            reversed.resize(static_cast<std::size_t>(width));
            hamming_row_avx512(left_codes, right_codes, width, disparities, out, stride,
                               reversed.data());
            return;
        }
        case sim::SimdLevel::kAvx2:
            return hamming_row_avx2(left_codes, right_codes, width, disparities, out, stride);
        case sim::SimdLevel::kScalar:
            return hamming_row_scalar(left_codes, right_codes, width, disparities, out, stride);
    }
}

CostVolume16 census_cost(const GreyImage& left, const GreyImage& right, int disparities,
                         int window_width, int window_height, sim::SimdLevel level) {
    const std::vector<std::uint64_t> cl =
        census_transform(left, window_width, window_height, level);
    const std::vector<std::uint64_t> cr =
        census_transform(right, window_width, window_height, level);
    const int w = left.width;
    CostVolume16 out(w, left.height, disparities);
    sim::parallel_for(
        tbb::blocked_range<int>(0, left.height, 8), [&](const tbb::blocked_range<int>& rows) {
            for (int y = rows.begin(); y != rows.end(); ++y) {
                const std::size_t i = static_cast<std::size_t>(y) * w;
                census_cost_row(cl.data() + i, cr.data() + i, w, disparities, out.at(0, y),
                                static_cast<std::size_t>(disparities), level);
            }
        });
    return out;
}

}  // namespace depthsim::estimators::stereo
