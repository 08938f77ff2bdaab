// Trajectories (sim/trajectory.h) against their closed forms, and a scene posed at other
// times (Scene::posed): moved instances are hit where the trajectory puts them, still
// ones are untouched, and emissive triangles move with their instance.

#include "sim/trajectory.h"

#include "sim/scene.h"

#include <gtest/gtest.h>

#include <cmath>

namespace depthsim::sim {
namespace {

Keyframe key(double t, const Vec3d& translation, double yaw_deg = 0.0) {
    Keyframe k;
    k.time_s = t;
    k.translation_m = translation;
    k.rotation = Eigen::AngleAxisd(radians(yaw_deg), Vec3d::UnitY());
    return k;
}

// Rounding of a few products and sums of unit-sized values: 1e-12 leaves room for
// ~1e3 ulps, far below any error the interpolation formulas could hide.
constexpr double kTight = 1e-12;

TEST(Trajectory, LinearKeyframesInterpolateAndHoldOutside) {
    const Trajectory t(KeyframeTrack{{key(1.0, {0, 0, 0}), key(3.0, {4, 2, 0})}});
    EXPECT_TRUE(t.moving());
    EXPECT_LT((t.at(2.0).translation() - Vec3d(2, 1, 0)).norm(), kTight);
    EXPECT_LT((t.at(1.5).translation() - Vec3d(1, 0.5, 0)).norm(), kTight);
    // Before the first and after the last keyframe the pose holds.
    EXPECT_LT((t.at(-5.0).translation() - Vec3d(0, 0, 0)).norm(), kTight);
    EXPECT_LT((t.at(9.0).translation() - Vec3d(4, 2, 0)).norm(), kTight);
}

TEST(Trajectory, RotationsAreSlerpedOnTheShorterArc) {
    const Trajectory t(KeyframeTrack{{key(0.0, {0, 0, 0}, 0.0), key(1.0, {0, 0, 0}, 90.0)}});
    // Slerp turns at constant angular speed: a quarter of the way, 22.5 degrees.
    const Eigen::AngleAxisd turn(t.at(0.25).linear());
    EXPECT_NEAR(turn.angle(), radians(22.5), kTight);
    EXPECT_NEAR(std::fabs(turn.axis().y()), 1.0, kTight);
    // 0 -> 350 degrees goes the short way, through 355 (-5) degrees.
    const Trajectory wrap(KeyframeTrack{{key(0.0, {0, 0, 0}, 0.0), key(1.0, {0, 0, 0}, 350.0)}});
    const Vec3d x = wrap.at(0.5).linear() * Vec3d::UnitX();
    EXPECT_NEAR(std::atan2(-x.z(), x.x()), radians(-5.0), kTight);
}

TEST(Trajectory, CubicPassesThroughItsKeysAndReproducesUniformMotion) {
    // Keys on a straight line at constant speed, unevenly spaced in time: the Hermite spline
    // with chord tangents reproduces a linear function exactly.
    const Vec3d v(1.0, -2.0, 0.5);
    KeyframeTrack track;
    track.interpolation = Interpolation::kCubic;
    for (double t : {0.0, 0.3, 1.0, 1.2, 2.5}) track.keys.push_back(key(t, v * t));
    const Trajectory trajectory(track);
    for (double t : {0.0, 0.1, 0.3, 0.77, 1.1, 2.0, 2.5}) {
        EXPECT_LT((trajectory.at(t).translation() - v * t).norm(), kTight) << t;
    }
    // A curved path: through every key, and not the polyline between them.
    KeyframeTrack curve;
    curve.interpolation = Interpolation::kCubic;
    curve.keys = {key(0.0, {0, 0, 0}), key(1.0, {1, 1, 0}), key(2.0, {2, 0, 0})};
    const Trajectory c(curve);
    for (const Keyframe& k : curve.keys) {
        EXPECT_LT((c.at(k.time_s).translation() - k.translation_m).norm(), kTight);
    }
    // Hermite on [0, 1] with m0 = (1, 1), m1 = (1, 0) at s = 0.5: y = 0.5 + 0.125 = 0.625.
    EXPECT_NEAR(c.at(0.5).translation().y(), 0.625, kTight);
}

TEST(Trajectory, ConstantVelocityIsMotionAt) {
    Affine3d rest = Affine3d::Identity();
    rest.translation() = Vec3d(1, 2, 3);
    const Motion motion{Vec3d(0.5, 0, 0), Vec3d(0, radians(30.0), 0)};
    const Trajectory t(rest, motion);
    EXPECT_TRUE(t.moving());
    EXPECT_TRUE(t.at(0.7).isApprox(motion.at(rest, 0.7), 0.0));
    EXPECT_FALSE(Trajectory(rest, Motion{}).moving());
    EXPECT_FALSE(Trajectory(KeyframeTrack{{key(0.0, {1, 0, 0}), key(1.0, {1, 0, 0})}}).moving());
}

// A 2 m square plane facing -z at z = 0 (object frame), one material.
SceneDesc plane_scene() {
    SceneDesc desc;
    desc.materials.push_back(Material{});
    TriangleMesh mesh;
    mesh.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    desc.prototypes.push_back(Prototype{"plane", {mesh}, nullptr});
    return desc;
}

TEST(ScenePosed, MovingInstancesAreHitWhereTheirTrajectoryPutsThem) {
    SceneDesc desc = plane_scene();
    Affine3d at_five = Affine3d::Identity();
    at_five.translation() = Vec3d(0, 0, 5);
    // A still plane at z = 5 and one receding at 2 m/s from z = 5, side by side.
    Affine3d left = at_five, right = at_five;
    left.translation().x() = -3.0;
    right.translation().x() = 3.0;
    desc.instances.emplace_back("still", 0, left);
    Instance moving("moving", 0, right);
    moving.trajectory =
        std::make_shared<const Trajectory>(right, Motion{Vec3d(0, 0, 2), Vec3d::Zero()});
    desc.instances.push_back(moving);
    const Scene scene(std::move(desc));
    EXPECT_TRUE(scene.moving());
    EXPECT_EQ(scene.time_s(), 0.0);

    const auto later = scene.posed(0.25);
    EXPECT_EQ(later->time_s(), 0.25);
    const Ray to_still{Vec3d(-3, 0, 0), Vec3d(0, 0, 1), 0.0, kInf};
    const Ray to_moving{Vec3d(3, 0, 0), Vec3d(0, 0, 1), 0.0, kInf};
    // The double-precision re-intersection gives the plane's distance to rounding.
    EXPECT_NEAR(scene.intersect(to_moving)->t, 5.0, kTight);
    EXPECT_NEAR(later->intersect(to_moving)->t, 5.5, kTight);
    EXPECT_NEAR(later->intersect(to_still)->t, 5.0, kTight);
    EXPECT_EQ(later->world_from_object(1).translation(), Vec3d(3, 0, 5.5));
    EXPECT_TRUE(later->world_from_object(0).isApprox(left, 0.0));
    // Posing again from a posed scene uses absolute time.
    EXPECT_NEAR(later->posed(1.0)->intersect(to_moving)->t, 7.0, kTight);
    // The original scene is unchanged.
    EXPECT_NEAR(scene.intersect(to_moving)->t, 5.0, kTight);
}

TEST(ScenePosed, EmissiveTrianglesMoveWithTheirInstance) {
    SceneDesc desc = plane_scene();
    desc.materials[0].emissive = Vec3d::Ones();
    desc.materials[0].emissive_strength = 1.0;
    Instance moving("lamp", 0, Affine3d::Identity());
    moving.trajectory = std::make_shared<const Trajectory>(Affine3d::Identity(),
                                                           Motion{Vec3d(0, 0, 4), Vec3d::Zero()});
    desc.instances.push_back(moving);
    const Scene scene(std::move(desc));
    const auto later = scene.posed(0.5);  // the lamp is at z = 2
    const int area = later->emitters().strategy_count() - 1;
    // Sampled from the origin, every point of the lamp lies in its plane z = 2.
    for (double u : {0.1, 0.5, 0.9}) {
        const auto sample =
            later->emitters().sample(area, Vec3d(0, 0, 0), Vec3d(0, 0, 1), u, 0.3, 0.7);
        ASSERT_TRUE(sample);
        EXPECT_NEAR((sample->wi * sample->distance).z(), 2.0, kTight);
    }
}

}  // namespace
}  // namespace depthsim::sim
