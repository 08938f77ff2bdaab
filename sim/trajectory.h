#pragma once
// How a rigid transform changes with scene time: the pose of a moving object or sensor.
//
// Three kinds, each a pure function of time:
// - constant velocity (sim::Motion): the linear velocity in the world frame, the angular
//   velocity about the transform's own origin;
// - keyframes: translation, rotation and scale at given times. Translation and scale are
//   interpolated linearly or by a cubic (Catmull–Rom tangents for uneven keyframe
//   spacing, one-sided at the ends, as a C1 Hermite spline); rotations always by slerp
//   on the shorter arc. Before the first keyframe and after the last the pose holds;
// - a node of an animated hierarchy (sim/node_animation.h, a glTF asset's animation),
//   placed by the asset's own transform or trajectory.

#include "sim/math.h"
#include "sim/node_animation.h"
#include "sim/pose.h"

#include <memory>
#include <variant>
#include <vector>

namespace depthsim::sim {

struct Keyframe {
    double time_s = 0.0;
    Vec3d translation_m{0.0, 0.0, 0.0};
    Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
    Vec3d scale{1.0, 1.0, 1.0};
};

enum class Interpolation { kLinear, kCubic };

/// Keyframes in strictly increasing time (at least one).
struct KeyframeTrack {
    std::vector<Keyframe> keys;
    Interpolation interpolation = Interpolation::kLinear;
};

/// The transform T(t) R(t) S(t) of `track` at `time_s`.
Affine3d keyframe_transform(const KeyframeTrack& track, double time_s);

class Trajectory {
  public:
    /// Still: at() is the identity at every time. (Built from Still{} out of line: the
    /// variant cannot be default-constructed where its alternatives are declared.)
    Trajectory();
    /// `rest` moved by `motion` (Motion::at: `rest` is the pose at t = 0).
    Trajectory(const Affine3d& rest, const Motion& motion);
    /// The keyframes' transforms.
    explicit Trajectory(KeyframeTrack track);
    /// Node `node` of `animation` placed by `placement` (an asset's trajectory; null: still
    /// at `fixed_placement`): at(t) = placement(t) * animation.root_from_node(node, t).
    Trajectory(std::shared_ptr<const NodeAnimation> animation, int node,
               std::shared_ptr<const Trajectory> placement, const Affine3d& fixed_placement);

    /// The transform at scene time `time_s`.
    Affine3d at(double time_s) const;
    /// False for a still trajectory (or a motion with zero velocities, or keyframes that
    /// are all alike). Decided once, at construction.
    bool moving() const { return m_moving; }
    /// True for constant velocity (or still): linear translation and rotation at a
    /// constant rate about a fixed axis.
    bool constant_velocity() const {
        return std::holds_alternative<Still>(m_kind) || std::holds_alternative<Velocity>(m_kind);
    }

  private:
    struct Still {
        Affine3d rest = Affine3d::Identity();
    };
    struct Velocity {
        Affine3d rest;
        Motion motion;
    };
    struct Articulated {
        std::shared_ptr<const NodeAnimation> animation;
        int node = 0;
        std::shared_ptr<const Trajectory> placement;
        Affine3d fixed_placement;
    };
    bool compute_moving() const;

    std::variant<Still, Velocity, KeyframeTrack, Articulated> m_kind;
    bool m_moving = false;
};

}  // namespace depthsim::sim
