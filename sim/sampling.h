#pragma once
// Warps from uniform random numbers to directions and points, with their
// densities, for Monte Carlo integration. All directions are unit vectors; all
// densities are with respect to solid angle (directions) or area (points).
//
// Shirley & Chiu's concentric disc map and Malley's method for cosine-weighted
// hemispheres (pbrt-v4, section A.5); Duff et al. 2017 for orthonormal bases.

#include "sim/math.h"

namespace depthsim::sim {

/// An orthonormal frame whose z axis is `n` (unit); to_local/to_world map vectors.
struct Frame3 {
    Vec3d s, t, n;
    explicit Frame3(const Vec3d& normal);
    Vec3d to_local(const Vec3d& v) const { return {v.dot(s), v.dot(t), v.dot(n)}; }
    Vec3d to_world(const Vec3d& v) const { return v.x() * s + v.y() * t + v.z() * n; }
};

/// Point in the unit disc from (u1, u2) in [0,1)^2, area-preserving (density 1/pi).
Vec2d sample_concentric_disc(double u1, double u2);
/// Cosine-weighted direction in the +z hemisphere; density cos(theta) / pi.
Vec3d sample_cosine_hemisphere(double u1, double u2);
inline double cosine_hemisphere_pdf(double cos_theta) {
    return cos_theta > 0 ? cos_theta / kPi : 0;
}
/// Uniform direction on the unit sphere; density 1 / (4 pi).
Vec3d sample_uniform_sphere(double u1, double u2);
/// Uniform direction in a cone of half-angle acos(cos_max) around +z; density
/// 1 / (2 pi (1 - cos_max)).
Vec3d sample_uniform_cone(double u1, double u2, double cos_max);
/// Barycentric weights (b1, b2) of a uniform point on a triangle.
Vec2d sample_uniform_triangle(double u1, double u2);

/// The power heuristic (beta = 2) weight of a sample of density `pdf_a` against
/// another strategy's `pdf_b` (Veach 1997, section 9.2.4).
inline double power_heuristic(double pdf_a, double pdf_b) {
    const double a2 = pdf_a * pdf_a;
    const double b2 = pdf_b * pdf_b;
    return a2 + b2 > 0.0 ? a2 / (a2 + b2) : 0.0;
}

}  // namespace depthsim::sim
