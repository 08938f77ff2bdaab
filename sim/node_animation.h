#pragma once
// An animated node hierarchy: the local transforms of a tree of nodes as functions of time,
// as glTF 2.0 animations define them (spec section 3.11 and Appendix C):
// - each node has a fixed local matrix, or translation T, rotation R (unit quaternion) and
//   scale S composed as T R S;
// - an animation curve (a glTF sampler and channel) drives one of a node's T, R or S over
//   key times, by STEP (the value of the last key at or before t), LINEAR (rotations by
//   slerp on the shorter arc) or CUBICSPLINE (a Hermite spline with the file's own
//   in- and out-tangents, scaled by the key interval; rotations normalised afterwards);
// - before a curve's first key and after its last the curve holds its end value.
//
// A clip's timing maps scene time to animation time: t_anim = start + offset + speed * t,
// wrapped into [start, end] when it loops (start and end: the earliest and latest key of
// all curves). A node's transform in the root frame is the product of its ancestors'.

#include "sim/math.h"

#include <memory>
#include <vector>

namespace depthsim::sim {

struct AnimationCurve {
    enum class Path { kTranslation, kRotation, kScale };
    enum class Mode { kStep, kLinear, kCubicSpline };
    Path path = Path::kTranslation;
    Mode mode = Mode::kLinear;
    std::vector<double> times;  // strictly increasing, s, at least one
    /// One value per key: xyz (translation, scale) or quaternion xyzw (rotation); for
    /// kCubicSpline three per key: in-tangent, value, out-tangent.
    std::vector<Vec4d> values;
    /// The curve's value at animation time `t`.
    Vec4d at(double t) const;
};

struct AnimatedNode {
    int parent = -1;  // index into the hierarchy's nodes, -1 = a root
    bool has_matrix = false;
    Affine3d matrix = Affine3d::Identity();  // when has_matrix (matrices are not animated)
    Vec3d translation{0.0, 0.0, 0.0};
    Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
    Vec3d scale{1.0, 1.0, 1.0};
    /// Curves driving T, R, S: indices into the hierarchy's curves, -1 = not animated.
    int curve[3] = {-1, -1, -1};
};

/// How a clip is played: animation time = start + offset_s + speed * scene time.
struct ClipTiming {
    double offset_s = 0.0;
    double speed = 1.0;
    bool loop = false;
};

class NodeAnimation {
  public:
    /// Nodes may come in any order, but their parent links must form a forest (checked);
    /// every curve must be well formed (checked). With no curves nothing moves.
    NodeAnimation(std::vector<AnimatedNode> nodes, std::vector<AnimationCurve> curves,
                  ClipTiming timing);

    std::size_t node_count() const { return m_nodes.size(); }
    /// The animation time at scene time `time_s`.
    double animation_time(double time_s) const;
    /// Node `node`'s local transform at animation time `t_anim`.
    Affine3d local(int node, double t_anim) const;
    /// Node `node`'s transform in the root frame at scene time `time_s`.
    Affine3d root_from_node(int node, double time_s) const;
    /// Every node's transform in the root frame at scene time `time_s` (one pass).
    std::vector<Affine3d> root_from_nodes(double time_s) const;
    /// True if a curve drives the node or one of its ancestors (and changes its value).
    bool animates(int node) const { return m_animated[static_cast<std::size_t>(node)]; }
    /// The first and last key time of all curves (0, 0 without curves).
    double start_s() const { return m_start; }
    double end_s() const { return m_end; }

  private:
    std::vector<AnimatedNode> m_nodes;
    std::vector<AnimationCurve> m_curves;
    ClipTiming m_timing;
    std::vector<bool> m_animated;
    std::vector<int> m_order;  // parents before children
    double m_start = 0.0;
    double m_end = 0.0;
};

}  // namespace depthsim::sim
