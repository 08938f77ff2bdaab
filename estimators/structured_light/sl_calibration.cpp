#include "estimators/structured_light/sl_calibration.h"

#include "sim/error.h"
#include "sim/lens_params.h"
#include "sim/params.h"

#include <fmt/format.h>

namespace depthsim::estimators::structured_light {

namespace {

using sim::Params;
using sim::Range;

sim::CameraModel read_lens(const Params& block, int& width, int& height) {
    width = static_cast<int>(block.integer("width", 1, 32768));
    height = static_cast<int>(block.integer("height", 1, 32768));
    const sim::Intrinsics k = sim::read_intrinsics(block.object("intrinsics"), width, height);
    const std::optional<Params> d = block.optional_object("distortion");
    return sim::CameraModel(width, height, k, d ? sim::read_distortion(*d) : sim::Distortion{});
}

sim::Affine3d read_rigid(const Params& block, const char* key) {
    const sim::Mat4d m = block.matrix4(key);
    const sim::Mat3d r = m.topLeftCorner<3, 3>();
    // A rotation to the precision of 16 printed digits (sidecars print doubles exactly).
    const bool rigid = (r * r.transpose() - sim::Mat3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
                       r.determinant() > 0.0 &&
                       (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() == 0.0;
    if (!rigid) block.fail(key, "must be a rigid transform (rotation and translation)");
    sim::Affine3d t = sim::Affine3d::Identity();
    t.matrix() = m;
    return t;
}

PixelNoise read_noise(const Params& root) {
    PixelNoise noise;
    const std::optional<Params> sensor = root.optional_object("sensor");
    if (!sensor) return noise;
    const std::optional<Params> pixel = sensor->optional_object("pixel");
    if (!pixel) return noise;
    noise.gain_dn_per_e = pixel->number("gain_dn_per_e", 0.0, Range::non_negative());
    noise.read_noise_e = pixel->number("read_noise_e", 0.0, Range::non_negative());
    noise.black_level_dn = pixel->number("black_level_dn", 0.0, Range::non_negative());
    return noise;
}

}  // namespace

SlCalibration read_sl_calibration(const nlohmann::json& document, const std::string& file) {
    const Params root = Params::root(document, file);
    SlCalibration cal;
    int width = 0;
    int height = 0;
    cal.camera = read_lens(root, width, height);
    const Params projector = root.object("projector");
    int pw = 0;
    int ph = 0;
    cal.projector = read_lens(projector, pw, ph);
    cal.camera_from_projector = read_rigid(projector, "camera_from_projector");
    if (!root.has("patterns")) root.fail("patterns", "is required (the projected pattern stack)");
    cal.patterns = sensors::read_pattern_stack(root, pw, ph, sensors::PatternImages::kSkip);
    cal.noise = read_noise(root);
    return cal;
}

}  // namespace depthsim::estimators::structured_light
