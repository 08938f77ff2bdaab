#pragma once
// subpixel_offset (disparity_selection.h) on 8 doubles at once, AVX-512: its operations in
// its order, so the same bits, for the vectorised fits of the selection and the refinement.
// Internal to estimators/stereo.

#include "estimators/stereo/disparity_selection.h"
#include "sim/simd.h"

#include <immintrin.h>

namespace depthsim::estimators::stereo {

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
DEPTHSIM_TARGET_AVX512 inline __m512d subpixel_offset_avx512(__m512d cm, __m512d c0, __m512d cp,
                                                             Subpixel mode) {
    const __m512d two = _mm512_set1_pd(2.0);
    __m512d den = _mm512_setzero_pd();
    if (mode == Subpixel::kParabola)
        den = _mm512_add_pd(_mm512_sub_pd(cm, _mm512_mul_pd(two, c0)), cp);
    if (mode == Subpixel::kEquiangular) den = _mm512_sub_pd(_mm512_max_pd(cm, cp), c0);
    const __mmask8 positive = _mm512_cmp_pd_mask(den, _mm512_setzero_pd(), _CMP_GT_OQ);
    const __m512d delta =
        _mm512_maskz_div_pd(positive, _mm512_sub_pd(cm, cp), _mm512_mul_pd(two, den));
    return _mm512_min_pd(_mm512_max_pd(delta, _mm512_set1_pd(-0.5)), _mm512_set1_pd(0.5));
}
#pragma GCC diagnostic pop

}  // namespace depthsim::estimators::stereo
