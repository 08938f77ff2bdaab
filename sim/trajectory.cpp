#include "sim/trajectory.h"

#include "sim/error.h"

#include <algorithm>

namespace depthsim::sim {

namespace {

// The cubic Hermite curve through p0 (s = 0) and p1 (s = 1) with tangents m0, m1 per unit
// of s.
Vec3d hermite(const Vec3d& p0, const Vec3d& m0, const Vec3d& p1, const Vec3d& m1, double s) {
    const double s2 = s * s;
    const double s3 = s2 * s;
    return (2.0 * s3 - 3.0 * s2 + 1.0) * p0 + (s3 - 2.0 * s2 + s) * m0 +
           (-2.0 * s3 + 3.0 * s2) * p1 + (s3 - s2) * m1;
}

// The tangent (per second) at key k of the values `value(k)`: the chord through its
// neighbours (Catmull–Rom for uneven spacing), one-sided at the ends.
template <typename Get>
Vec3d tangent(const std::vector<Keyframe>& keys, std::size_t k, Get value) {
    const std::size_t a = k == 0 ? 0 : k - 1;
    const std::size_t b = std::min(k + 1, keys.size() - 1);
    return (value(keys[b]) - value(keys[a])) / (keys[b].time_s - keys[a].time_s);
}

}  // namespace

Affine3d keyframe_transform(const KeyframeTrack& track, double time_s) {
    const std::vector<Keyframe>& keys = track.keys;
    DS_CHECK(!keys.empty(), "no keyframes");
    Vec3d translation = keys.front().translation_m;
    Eigen::Quaterniond rotation = keys.front().rotation;
    Vec3d scale = keys.front().scale;
    if (keys.size() > 1 && time_s >= keys.back().time_s) {
        translation = keys.back().translation_m;
        rotation = keys.back().rotation;
        scale = keys.back().scale;
    } else if (keys.size() > 1 && time_s > keys.front().time_s) {
        // keys[k].time_s <= time_s < keys[k + 1].time_s
        const auto next =
            std::upper_bound(keys.begin(), keys.end(), time_s,
                             [](double t, const Keyframe& key) { return t < key.time_s; });
        const std::size_t k = static_cast<std::size_t>(next - keys.begin()) - 1;
        const Keyframe& k0 = keys[k];
        const Keyframe& k1 = keys[k + 1];
        const double span = k1.time_s - k0.time_s;
        const double s = (time_s - k0.time_s) / span;
        rotation = k0.rotation.slerp(s, k1.rotation);
        if (track.interpolation == Interpolation::kCubic && keys.size() > 2) {
            const auto t_of = [](const Keyframe& key) { return key.translation_m; };
            const auto s_of = [](const Keyframe& key) { return key.scale; };
            translation = hermite(k0.translation_m, span * tangent(keys, k, t_of), k1.translation_m,
                                  span * tangent(keys, k + 1, t_of), s);
            scale = hermite(k0.scale, span * tangent(keys, k, s_of), k1.scale,
                            span * tangent(keys, k + 1, s_of), s);
        } else {
            translation = (1.0 - s) * k0.translation_m + s * k1.translation_m;
            scale = (1.0 - s) * k0.scale + s * k1.scale;
        }
    }
    Affine3d out = Affine3d::Identity();
    out.linear() = rotation.normalized().toRotationMatrix() * scale.asDiagonal();
    out.translation() = translation;
    return out;
}

Trajectory::Trajectory() : m_kind(Still{}) {}

Trajectory::Trajectory(const Affine3d& rest, const Motion& motion)
    : m_kind(Velocity{rest, motion}), m_moving(compute_moving()) {}

Trajectory::Trajectory(KeyframeTrack track) : m_kind(std::move(track)) {
    const auto& keys = std::get<KeyframeTrack>(m_kind).keys;
    DS_CHECK(!keys.empty(), "no keyframes");
    for (std::size_t k = 1; k < keys.size(); ++k) {
        DS_CHECK(keys[k].time_s > keys[k - 1].time_s, "keyframe {} not after {}", k, k - 1);
    }
    m_moving = compute_moving();
}

Trajectory::Trajectory(std::shared_ptr<const NodeAnimation> animation, int node,
                       std::shared_ptr<const Trajectory> placement, const Affine3d& fixed_placement)
    : m_kind(Articulated{std::move(animation), node, std::move(placement), fixed_placement}) {
    const auto& a = std::get<Articulated>(m_kind);
    DS_CHECK(a.animation && node >= 0 && static_cast<std::size_t>(node) < a.animation->node_count(),
             "node {}", node);
    m_moving = compute_moving();
}

Affine3d Trajectory::at(double time_s) const {
    if (const auto* still = std::get_if<Still>(&m_kind)) return still->rest;
    if (const auto* v = std::get_if<Velocity>(&m_kind)) return v->motion.at(v->rest, time_s);
    if (const auto* a = std::get_if<Articulated>(&m_kind)) {
        const Affine3d placement = a->placement ? a->placement->at(time_s) : a->fixed_placement;
        return placement * a->animation->root_from_node(a->node, time_s);
    }
    return keyframe_transform(std::get<KeyframeTrack>(m_kind), time_s);
}

bool Trajectory::compute_moving() const {
    if (std::holds_alternative<Still>(m_kind)) return false;
    if (const auto* v = std::get_if<Velocity>(&m_kind)) return v->motion.moving();
    if (const auto* a = std::get_if<Articulated>(&m_kind)) {
        return a->animation->animates(a->node) || (a->placement && a->placement->moving());
    }
    const auto& keys = std::get<KeyframeTrack>(m_kind).keys;
    for (const Keyframe& key : keys) {
        if (key.translation_m != keys.front().translation_m ||
            key.rotation.coeffs() != keys.front().rotation.coeffs() ||
            key.scale != keys.front().scale) {
            return true;
        }
    }
    return false;
}

}  // namespace depthsim::sim
