#pragma once
// The Middlebury 2014 stereo layout (Scharstein et al., "High-resolution stereo
// datasets with subpixel-accurate ground truth", GCPR 2014; vision.middlebury.edu/
// stereo/data/scenes2014), so existing tools read a rendered rectified pair:
//
//   im0.png, im1.png      left and right image, 8-bit (grey from raw DN, or sRGB)
//   disp0GT.pfm           left disparity (px; x_right = x_left - d), +inf = unknown
//   disp1GT.pfm           right disparity (x_left = x_right + d), +inf = unknown
//   mask0nocc.png         left: 255 non-occluded, 128 occluded, 0 no ground truth
//   mask1nocc.png         the same for the right view
//   calib.txt             cam0, cam1, doffs, baseline (mm), width, height, ndisp,
//                         isint, vmin, vmax, dyavg, dymax

#include "sim/camera_model.h"
#include "sim/frame.h"

#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace depthsim::sensors {

/// Where im0/im1 come from: raw DN as grey, round(255 DN / adc_max_dn); or the
/// R, G, B radiance as sRGB with one exposure for both views (the left view's 99th
/// luminance percentile at 0.8, as the frame previews).
enum class MiddleburyImage { kRaw, kRadiance };

struct MiddleburyPair {
    const sim::Frame* left = nullptr;  // channels raw or R, G, B; disparity; mask.nonocc
    const sim::Frame* right = nullptr;
    sim::Intrinsics cam0;
    sim::Intrinsics cam1;
    double baseline_m = 0.0;
    double adc_max_dn = 1.0;
    MiddleburyImage image = MiddleburyImage::kRaw;
};

/// calib.txt's text for the pair (numbers in shortest round-trip form; doffs =
/// cx1 - cx0; ndisp = ceil(max disparity) + 1; vmin, vmax = floor(min) and ceil(max)
/// of the finite disparities of both views; isint = 0; dyavg = dymax = 0, a rendered
/// rig being exactly rectified).
std::string middlebury_calib(const sim::Intrinsics& cam0, const sim::Intrinsics& cam1,
                             double baseline_m, int width, int height, std::span<const float> disp0,
                             std::span<const float> disp1);

/// Writes the files above into `dir` all or none: into a temporary sibling folder,
/// renamed onto `dir` when complete (an existing `dir` is replaced). Returns the
/// paths. Throws IoError naming the file or folder that could not be written.
std::vector<std::filesystem::path> write_middlebury(const std::filesystem::path& dir,
                                                    const MiddleburyPair& pair);

}  // namespace depthsim::sensors
