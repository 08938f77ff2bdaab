#pragma once
// Gray-code decoding of a captured pattern stack: per camera pixel, the projector column
// (and row) index whose binary-reflected Gray code the bit images spell.
//
// Bit b of a pixel is 1 where pattern_b > inverse_b (inverse thresholding: immune to the
// albedo and the ambient light); without inverse images the threshold is the mean of the
// white and black images. A pixel is refused (reason):
//   kLowContrast   white - black < max(min_contrast_dn, contrast_sigmas * sigma): shadow,
//                  outside the projector, or too dark;
//   kAmbiguousBit  |pattern_b - inverse_b| < max(min_bit_difference_dn, bit_sigmas * sigma)
//                  for some bit b: the pixel straddles a stripe edge or is noise;
//   kOutOfRange    the decoded index is >= the projector's width (height).
// The reason follows the columns (and white/black); a row that fails the bit or range test
// only loses its row index (-1), so the pixel can still be triangulated from its column.
// sigma is the standard deviation of the difference of the two DN values under the pixel
// noise model (PixelNoise: shot, read and quantisation noise).
//
// Pixels are independent, so the result does not depend on the thread count.

#include "estimators/structured_light/sl_calibration.h"
#include "sensors/structured_light/patterns.h"

#include <cstdint>
#include <span>
#include <vector>

namespace depthsim::estimators::structured_light {

/// Why a pixel has no decoded value (the output channel decode.reason).
enum class DecodeReason : std::uint8_t {
    kValid = 0,
    kLowContrast = 1,
    kAmbiguousBit = 2,
    kOutOfRange = 3,
    kLowModulation = 4,   ///< phase shift: fringe amplitude below the threshold
    kPhaseMismatch = 5,   ///< phase shift: unwrapped coordinate disagrees with the Gray code
    kNoIntersection = 6,  ///< triangulation: rays parallel or the point behind a centre
};

/// Plane indices (into the captured stack) of one axis's Gray code bits, MSB first.
struct GrayAxisLayout {
    std::vector<int> bits;
    std::vector<int> inverses;  ///< same length as bits, or empty
    int index_count = 0;        ///< projector width (columns) or height (rows)
};

/// Where the Gray-code images of a stack are; -1 / empty where absent.
struct GrayLayout {
    int white = -1;
    int black = -1;
    GrayAxisLayout columns;
    GrayAxisLayout rows;
};

/// Finds the Gray-code images of `stack` by name; throws sim::Error when a coded axis can
/// be thresholded neither by inverses nor by white and black.
GrayLayout gray_layout(const sensors::PatternStack& stack);

struct GrayDecodeOptions {
    double contrast_sigmas = 5.0;  ///< white - black must exceed this many sigma
    double min_contrast_dn = 0.0;  ///< and this many DN
    /// |pattern - inverse| must exceed this many sigma. Off (0) by default: a pixel whose
    /// footprint straddles a column boundary decodes to one of the two columns it sees,
    /// which is all its footprint can tell; refusing such pixels costs more coverage than
    /// it saves errors (measured in tests/estimators/structured_light_estimator_test.cpp).
    double bit_sigmas = 0.0;
    double min_bit_difference_dn = 0.0;  ///< and this many DN
};

/// Per camera pixel: the decoded index (-1 where refused) and the reason.
struct GrayAxisDecoding {
    std::vector<std::int32_t> index;
};

struct GrayDecoding {
    GrayAxisDecoding columns;  ///< empty index vector when the stack codes no columns
    GrayAxisDecoding rows;
    std::vector<DecodeReason> reason;
};

/// Decodes the captured `planes` (stack order, width * height DN each).
GrayDecoding decode_gray(std::span<const std::span<const float>> planes, int width, int height,
                         const GrayLayout& layout, const PixelNoise& noise,
                         const GrayDecodeOptions& options);

}  // namespace depthsim::estimators::structured_light
