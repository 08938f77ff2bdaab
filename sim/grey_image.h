#pragma once
// Grey maps stored in colour or with alpha, as published datasets and image tools often
// save them: a Middlebury ground truth re-saved as 8-bit RGB with three equal channels, a
// mask written as grey + alpha. Such a file is read as grey only where that is
// unambiguous: every pixel has R = G = B, and alpha (when present) is opaque everywhere.

#include "sim/png_io.h"

#include <string>

namespace depthsim::sim {

/// The value of an opaque alpha sample in `image` (samples as read_image gives them): 255
/// (8-bit), 65535 (16-bit), 4294967295 (32-bit integer) or 1 (floats).
double opaque_alpha(const ImageF& image);

/// `image` as one grey channel: 1 channel as is; 2 (grey + alpha) when alpha is opaque at
/// every pixel; 3 (R, G, B) when R = G = B at every pixel (NaN equals NaN); 4 (R, G, B, A)
/// when both hold. Throws ConfigError "FILE: ..." naming the channels, what was expected
/// and the first pixel (x, y from the top left) where it does not hold, or the channel
/// count when it is not 1 to 4.
ImageF grey_from_image(ImageF image, const std::string& file);

}  // namespace depthsim::sim
