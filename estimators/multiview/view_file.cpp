#include "estimators/multiview/view_file.h"

#include "estimators/tof/tof_frame.h"
#include "sim/error.h"
#include "sim/lens_params.h"
#include "sim/params.h"

#include <fmt/format.h>

namespace depthsim::estimators {

namespace {

constexpr std::int64_t kMaxImageSide = 1 << 16;

// The rigid part of a 4x4 matrix; ConfigError unless it is a rotation and translation.
sim::Affine3d rigid(const sim::Params& root, const char* key) {
    const sim::Mat4d m = root.matrix4(key);
    sim::Affine3d pose(m);
    const sim::Mat3d r = pose.linear();
    const bool orthonormal =
        (r.transpose() * r - sim::Mat3d::Identity()).norm() < 1e-6 && r.determinant() > 0.0;
    const bool affine = m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1));
    if (!orthonormal || !affine)
        root.fail_value(key, "must be a rigid transform (rotation, translation)");
    return pose;
}

}  // namespace

ViewFile read_view_file(const std::filesystem::path& exr_path, const std::string& channel) {
    tof::FrameFile file = tof::read_frame_file(exr_path);
    const sim::Params root = sim::Params::root(file.metadata, file.metadata_name);
    const int width = static_cast<int>(root.integer("width", 1, kMaxImageSide));
    const int height = static_cast<int>(root.integer("height", 1, kMaxImageSide));
    if (width != file.frame.width() || height != file.frame.height()) {
        root.fail_value("width", fmt::format("{}x{} does not match the EXR's {}x{}", width, height,
                                             file.frame.width(), file.frame.height()));
    }
    const sim::Intrinsics k = sim::read_intrinsics(root.object("intrinsics"), width, height);
    sim::Distortion d;
    if (const auto distortion = root.optional_object("distortion"))
        d = sim::read_distortion(*distortion);
    const sim::Affine3d pose = rigid(root, "world_from_camera");
    const double scale =
        1.0 / root.optional_number("adc_max_dn", sim::Range::positive()).value_or(1.0);

    const sim::Frame& frame = file.frame;
    std::vector<float> grey(static_cast<std::size_t>(width) * height);
    const sim::Channel* grey_channel = frame.find(channel);
    if (!grey_channel) {
        throw sim::ConfigError(
            file.exr_name, "",
            fmt::format("has no channel \"{}\" (choose one with --channel)", channel));
    }
    if (grey_channel->type() == sim::ChannelType::kFloat32) {
        const auto values = frame.floats(channel);
        for (std::size_t i = 0; i < grey.size(); ++i)
            grey[i] = static_cast<float>(values[i] * scale);
    } else {
        const auto values = frame.uints(channel);
        for (std::size_t i = 0; i < grey.size(); ++i)
            grey[i] = static_cast<float>(values[i] * scale);
    }
    ViewFile out{CalibratedView{sim::CameraModel(width, height, k, d), pose, std::move(grey)},
                 file.exr_name, std::nullopt};
    if (const sim::Channel* z_channel = frame.find("Z");
        z_channel && z_channel->type() == sim::ChannelType::kFloat32) {
        const auto z = frame.floats("Z");
        out.ground_truth_z_m.emplace(z.begin(), z.end());
    }
    return out;
}

}  // namespace depthsim::estimators
