#include "scenes/transform_block.h"

#include <fmt/format.h>

#include <cmath>

namespace depthsim::scenes {

using sim::Range;
using sim::Vec3d;

namespace {

sim::Affine3d read_matrix_transform(const sim::Params& block) {
    for (const char* key : {"translation_m", "rotation_deg", "scale"}) {
        if (block.has(key)) block.fail(key, "give either matrix or translation/rotation/scale");
    }
    const sim::Mat4d m = block.matrix4("matrix");
    if (m.row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) {
        block.fail_value("matrix", "must be affine (last row 0 0 0 1)");
    }
    const double det = m.topLeftCorner<3, 3>().determinant();
    // Scales below 1e-9 per axis (det < 1e-27) would make normals meaningless.
    if (!(std::fabs(det) > 1e-27)) block.fail_value("matrix", "must be invertible");
    sim::Affine3d t = sim::Affine3d::Identity();
    t.matrix() = m;
    return t;
}

Vec3d read_scale(const sim::Params& block) {
    if (!block.has("scale")) {
        block.record("scale", 1.0);
        return Vec3d::Ones();
    }
    const nlohmann::json& value = block.raw("scale");
    if (value.is_number()) {
        return Vec3d::Constant(block.number("scale", Range::positive()));
    }
    return block.vec3("scale", Range::positive());
}

}  // namespace

sim::Affine3d read_transform(const sim::Params& block) {
    if (block.has("matrix")) {
        const sim::Affine3d t = read_matrix_transform(block);
        block.finish();
        return t;
    }
    const Vec3d translation = block.vec3("translation_m", Vec3d::Zero());
    const Vec3d rotation_deg = block.vec3("rotation_deg", Vec3d::Zero());
    const Vec3d scale = read_scale(block);
    block.finish();
    const Eigen::Matrix3d rotation =
        (Eigen::AngleAxisd(sim::radians(rotation_deg.z()), Vec3d::UnitZ()) *
         Eigen::AngleAxisd(sim::radians(rotation_deg.y()), Vec3d::UnitY()) *
         Eigen::AngleAxisd(sim::radians(rotation_deg.x()), Vec3d::UnitX()))
            .toRotationMatrix();
    sim::Affine3d t = sim::Affine3d::Identity();
    t.linear() = rotation * scale.asDiagonal();
    t.translation() = translation;
    return t;
}

sim::Affine3d read_optional_transform(const sim::Params& parent) {
    const auto block = parent.optional_object("transform");
    return block ? read_transform(*block) : sim::Affine3d::Identity();
}

namespace {

sim::KeyframeTrack read_keyframes(const sim::Params& animation) {
    sim::KeyframeTrack track;
    const std::string interpolation =
        animation.choice("interpolation", {"linear", "cubic"}, "linear");
    track.interpolation =
        interpolation == "cubic" ? sim::Interpolation::kCubic : sim::Interpolation::kLinear;
    if (!animation.has("keyframes")) animation.fail("keyframes", "is required");
    const std::vector<sim::Params> keys = animation.objects("keyframes");
    if (keys.empty()) animation.fail_value("keyframes", "must hold at least one keyframe");
    for (const sim::Params& key : keys) {
        sim::Keyframe k;
        k.time_s = key.number("time_s");
        if (!track.keys.empty() && !(k.time_s > track.keys.back().time_s)) {
            key.fail_value("time_s", fmt::format("must be later than the keyframe before ({:g} s)",
                                                 track.keys.back().time_s));
        }
        k.translation_m = key.vec3("translation_m", Vec3d::Zero());
        const Vec3d rotation_deg = key.vec3("rotation_deg", Vec3d::Zero());
        k.rotation = Eigen::AngleAxisd(sim::radians(rotation_deg.z()), Vec3d::UnitZ()) *
                     Eigen::AngleAxisd(sim::radians(rotation_deg.y()), Vec3d::UnitY()) *
                     Eigen::AngleAxisd(sim::radians(rotation_deg.x()), Vec3d::UnitX());
        k.scale = read_scale(key);
        key.finish();
        track.keys.push_back(k);
    }
    animation.finish();
    return track;
}

}  // namespace

std::shared_ptr<const sim::Trajectory> read_object_trajectory(const sim::Params& parent,
                                                              const sim::Affine3d& rest) {
    if (parent.has("motion") && parent.has("animation")) {
        parent.fail("animation", "give either motion or animation, not both");
    }
    if (const auto motion = parent.optional_object("motion")) {
        return std::make_shared<const sim::Trajectory>(rest, sim::read_motion(motion));
    }
    if (const auto animation = parent.optional_object("animation")) {
        if (parent.has("transform")) {
            parent.fail("animation", "replaces \"transform\": give the transform in the keyframes");
        }
        return std::make_shared<const sim::Trajectory>(read_keyframes(*animation));
    }
    return nullptr;
}

}  // namespace depthsim::scenes
