#include "sim/node_animation.h"

#include "sim/error.h"

#include <algorithm>
#include <cmath>

namespace depthsim::sim {

namespace {

Eigen::Quaterniond to_quaternion(const Vec4d& xyzw) {
    return Eigen::Quaterniond(xyzw.w(), xyzw.x(), xyzw.y(), xyzw.z());
}

Vec4d to_xyzw(const Eigen::Quaterniond& q) { return Vec4d(q.x(), q.y(), q.z(), q.w()); }

}  // namespace

Vec4d AnimationCurve::at(double t) const {
    const std::size_t keys = times.size();
    const bool cubic = mode == Mode::kCubicSpline;
    // The value (not a tangent) of key k.
    const auto value = [&](std::size_t k) { return cubic ? values[3 * k + 1] : values[k]; };
    if (keys == 1 || !(t > times.front())) return value(0);
    if (t >= times.back()) return value(keys - 1);
    // times[k] <= t < times[k + 1]
    const std::size_t k =
        static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) -
        1;
    const double span = times[k + 1] - times[k];
    const double s = (t - times[k]) / span;
    switch (mode) {
        case Mode::kStep:
            return value(k);
        case Mode::kLinear:
            if (path == Path::kRotation) {
                // Eigen's slerp takes the shorter arc, as the spec's reference slerp does.
                return to_xyzw(to_quaternion(value(k)).slerp(s, to_quaternion(value(k + 1))));
            }
            return (1.0 - s) * value(k) + s * value(k + 1);
        case Mode::kCubicSpline:
        default: {
            // Spec Appendix C: p(s) = (2s^3 - 3s^2 + 1) v_k + span (s^3 - 2s^2 + s) b_k
            //                       + (-2s^3 + 3s^2) v_k+1 + span (s^3 - s^2) a_k+1,
            // b_k the out-tangent of key k and a_k+1 the in-tangent of key k + 1.
            const double s2 = s * s;
            const double s3 = s2 * s;
            const Vec4d out_tangent = values[3 * k + 2];
            const Vec4d in_tangent = values[3 * (k + 1)];
            Vec4d p = (2.0 * s3 - 3.0 * s2 + 1.0) * value(k) +
                      span * (s3 - 2.0 * s2 + s) * out_tangent +
                      (-2.0 * s3 + 3.0 * s2) * value(k + 1) + span * (s3 - s2) * in_tangent;
            if (path == Path::kRotation) p.normalize();
            return p;
        }
    }
}

NodeAnimation::NodeAnimation(std::vector<AnimatedNode> nodes, std::vector<AnimationCurve> curves,
                             ClipTiming timing)
    : m_nodes(std::move(nodes)), m_curves(std::move(curves)), m_timing(timing) {
    DS_CHECK(std::isfinite(m_timing.offset_s) && std::isfinite(m_timing.speed), "timing");
    const std::size_t n = m_nodes.size();
    bool any_key = false;
    std::vector<bool> drives(n, false);  // a curve on the node itself changes its value
    for (std::size_t i = 0; i < n; ++i) {
        const AnimatedNode& node = m_nodes[i];
        DS_CHECK(node.parent >= -1 && node.parent < static_cast<int>(n), "node {} parent {}", i,
                 node.parent);
        for (int c : node.curve) {
            if (c < 0) continue;
            DS_CHECK(!node.has_matrix && c < static_cast<int>(m_curves.size()), "node {} curve {}",
                     i, c);
            const AnimationCurve& curve = m_curves[static_cast<std::size_t>(c)];
            const std::size_t per_key = curve.mode == AnimationCurve::Mode::kCubicSpline ? 3 : 1;
            DS_CHECK(!curve.times.empty() && curve.values.size() == per_key * curve.times.size(),
                     "curve {}: {} times, {} values", c, curve.times.size(), curve.values.size());
            for (std::size_t k = 1; k < curve.times.size(); ++k) {
                DS_CHECK(curve.times[k] > curve.times[k - 1], "curve {} key {}", c, k);
            }
            m_start = any_key ? std::min(m_start, curve.times.front()) : curve.times.front();
            m_end = any_key ? std::max(m_end, curve.times.back()) : curve.times.back();
            any_key = true;
            for (std::size_t v = 0; v < curve.values.size(); ++v) {
                if (curve.values[v] != curve.values[per_key == 3 ? 1 : 0]) drives[i] = true;
            }
        }
    }
    // Parents before children: repeatedly take the nodes whose parent is placed; a cycle
    // leaves nodes over.
    std::vector<bool> placed(n, false);
    m_order.reserve(n);
    for (bool progress = true; progress && m_order.size() < n;) {
        progress = false;
        for (std::size_t i = 0; i < n; ++i) {
            const int parent = m_nodes[i].parent;
            if (placed[i] || (parent >= 0 && !placed[static_cast<std::size_t>(parent)])) continue;
            placed[i] = true;
            m_order.push_back(static_cast<int>(i));
            progress = true;
        }
    }
    DS_CHECK(m_order.size() == n, "the node parents form a cycle");
    m_animated.assign(n, false);
    for (int i : m_order) {
        const int parent = m_nodes[static_cast<std::size_t>(i)].parent;
        m_animated[static_cast<std::size_t>(i)] =
            drives[static_cast<std::size_t>(i)] ||
            (parent >= 0 && m_animated[static_cast<std::size_t>(parent)]);
    }
}

double NodeAnimation::animation_time(double time_s) const {
    const double t = m_start + m_timing.offset_s + m_timing.speed * time_s;
    const double length = m_end - m_start;
    if (!m_timing.loop || !(length > 0.0)) return t;
    double phase = std::fmod(t - m_start, length);
    if (phase < 0.0) phase += length;
    return m_start + phase;
}

Affine3d NodeAnimation::local(int node_index, double t_anim) const {
    const AnimatedNode& node = m_nodes[static_cast<std::size_t>(node_index)];
    if (node.has_matrix) return node.matrix;
    Vec3d translation = node.translation;
    Eigen::Quaterniond rotation = node.rotation;
    Vec3d scale = node.scale;
    if (node.curve[0] >= 0) {
        translation = m_curves[static_cast<std::size_t>(node.curve[0])].at(t_anim).head<3>();
    }
    if (node.curve[1] >= 0) {
        rotation = to_quaternion(m_curves[static_cast<std::size_t>(node.curve[1])].at(t_anim));
    }
    if (node.curve[2] >= 0) {
        scale = m_curves[static_cast<std::size_t>(node.curve[2])].at(t_anim).head<3>();
    }
    Affine3d out = Affine3d::Identity();
    out.linear() = rotation.normalized().toRotationMatrix() * scale.asDiagonal();
    out.translation() = translation;
    return out;
}

Affine3d NodeAnimation::root_from_node(int node, double time_s) const {
    const double t_anim = animation_time(time_s);
    Affine3d out = local(node, t_anim);
    for (int p = m_nodes[static_cast<std::size_t>(node)].parent; p >= 0;
         p = m_nodes[static_cast<std::size_t>(p)].parent) {
        out = local(p, t_anim) * out;
    }
    return out;
}

std::vector<Affine3d> NodeAnimation::root_from_nodes(double time_s) const {
    const double t_anim = animation_time(time_s);
    std::vector<Affine3d> out(m_nodes.size(), Affine3d::Identity());
    for (int i : m_order) {
        const int parent = m_nodes[static_cast<std::size_t>(i)].parent;
        const Affine3d l = local(i, t_anim);
        out[static_cast<std::size_t>(i)] =
            parent >= 0 ? Affine3d(out[static_cast<std::size_t>(parent)] * l) : l;
    }
    return out;
}

}  // namespace depthsim::sim
