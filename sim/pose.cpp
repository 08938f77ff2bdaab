#include "sim/pose.h"

#include <fmt/format.h>

#include <cmath>

namespace depthsim::sim {

std::optional<Affine3d> look_at(const Vec3d& position, const Vec3d& target, const Vec3d& up) {
    const Vec3d forward = target - position;
    if (!(forward.norm() > 0.0)) return std::nullopt;
    const Vec3d z = forward.normalized();
    const Vec3d up_perp = up - up.dot(z) * z;
    // Reject an up vector within ~0.06 degrees of the view direction.
    if (!(up_perp.norm() > 1e-3 * up.norm())) return std::nullopt;
    const Vec3d y = -up_perp.normalized();  // image y points down
    const Vec3d x = y.cross(z);
    Affine3d world_from_camera = Affine3d::Identity();
    world_from_camera.linear().col(0) = x;
    world_from_camera.linear().col(1) = y;
    world_from_camera.linear().col(2) = z;
    world_from_camera.translation() = position;
    return world_from_camera;
}

Affine3d Motion::at(const Affine3d& at_zero, double t_s) const {
    if (!moving()) return at_zero;
    Affine3d out = at_zero;
    const Vec3d turn = angular_velocity_rad_s * t_s;
    if (turn.norm() > 0.0) {
        out.linear() =
            Eigen::AngleAxisd(turn.norm(), turn.normalized()).toRotationMatrix() * at_zero.linear();
    }
    out.translation() = at_zero.translation() + velocity_m_s * t_s;
    return out;
}

Motion read_motion(const std::optional<Params>& block) {
    Motion m;
    if (!block) return m;
    m.velocity_m_s = block->vec3("velocity_m_s", Vec3d::Zero());
    m.angular_velocity_rad_s = block->vec3("angular_velocity_deg_s", Vec3d::Zero()) * (kPi / 180.0);
    block->finish();
    return m;
}

nlohmann::json matrix4_json(const Mat4d& m) {
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 4; ++r) {
        rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
    }
    return rows;
}

Affine3d read_pose(const Params& pose, const char* matrix_key) {
    if (pose.has(matrix_key)) {
        if (pose.has("position_m") || pose.has("look_at_m") || pose.has("up")) {
            pose.fail(matrix_key, fmt::format("give either {} or position_m/look_at_m/up, not both",
                                              matrix_key));
        }
        const Mat4d m = pose.matrix4(matrix_key);
        const Mat3d r = m.topLeftCorner<3, 3>();
        // A rigid transform: orthonormal rotation (to 1e-6, what 6-7 printed digits
        // give), determinant +1, last row 0 0 0 1.
        const double orthogonality = (r.transpose() * r - Mat3d::Identity()).norm();
        if (orthogonality > 1e-6 || r.determinant() < 0.0 ||
            m.row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) {
            pose.fail(matrix_key,
                      fmt::format("must be a rigid transform (orthonormal rotation with "
                                  "determinant +1, last row 0 0 0 1), got |R^T R - I| = {:.3g}, "
                                  "det R = {:.6g}",
                                  orthogonality, r.determinant()));
        }
        Affine3d world_from_camera = Affine3d::Identity();
        world_from_camera.matrix() = m;
        pose.finish();
        return world_from_camera;
    }
    const Vec3d position = pose.vec3("position_m");
    const Vec3d target = pose.vec3("look_at_m");
    const Vec3d up = pose.vec3("up", Vec3d(0.0, 1.0, 0.0));
    pose.finish();
    if (!((target - position).norm() > 0.0)) {
        pose.fail("look_at_m", "must differ from position_m");
    }
    const auto world_from_camera = look_at(position, target, up);
    if (!world_from_camera) pose.fail("up", "must not be parallel to the view direction");
    return *world_from_camera;
}

}  // namespace depthsim::sim
