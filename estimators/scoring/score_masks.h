#pragma once
// The regions a score is split by: masks from the ground truth frame's channels, by name,
// or from mask files.
//
//   name          pixels included (1)
//   nonocc        GT channel mask.nonocc > 0.5 (seen by both views of a stereo rig)
//   disc          GT channel mask.disc > 0.5 (near a depth discontinuity)
//   proj_shadow   GT channel mask.proj_shadow > 0.5 (not lit by the projector)
//   mpi           GT channel tof.direct_fraction < mpi_direct_fraction (multipath-affected)
//   saturated     GT channel mask.saturated > 0.5, else the prediction's invalid_reason bit 2
//   low_signal    GT channel mask.low_signal > 0.5, else the prediction's invalid_reason bit 1
//   NAME          GT channel mask.NAME, else channel NAME, > 0.5
//   FILE          a mask image (see read_mask_file); the mask is named after the file's stem

#include "estimators/scoring/score_map.h"

#include <cstdint>
#include <string>
#include <vector>

namespace depthsim::estimators::scoring {

/// A named region: pixels where `include` is 1 are scored.
struct ScoreMask {
    std::string name;
    std::vector<std::uint8_t> include;
};

/// Parameters of the masks derived from ground truth.
struct MaskOptions {
    /// `mpi` holds the pixels whose direct share of the returned ToF signal is below this.
    double mpi_direct_fraction = 0.9;
};

/// Reads a mask file of `width` x `height` pixels: a grey image, or grey stored as RGB with
/// R = G = B or with opaque alpha (sim/grey_image.h). An 8-bit image follows the Middlebury
/// SDK (evaldisp: a pixel is evaluated only where the mask is 255; mask0nocc.png's 128 =
/// occluded and 0 = unknown are out), unless it holds only 0 and 1 (then 1 = in); a 16-bit
/// image: 65535 = in, unless only 0 and 1; a float image, EXR channel ("F.exr:channel",
/// default the first channel) or .npy: > 0.5 = in. Throws ConfigError naming the file when
/// its size differs, IoError when it cannot be read.
ScoreMask read_mask_file(const std::string& spec, int width, int height);

/// The mask `spec`: a file when it names an existing file or has an image extension, else
/// one of the names above, looked up in `gt.frame` (and `pred.frame` for saturated and
/// low_signal). Throws ConfigError "--mask NAME: ..." naming what is missing.
ScoreMask make_mask(const std::string& spec, const ScoreMap& gt, const ScoreMap& pred,
                    const MaskOptions& options);

}  // namespace depthsim::estimators::scoring
