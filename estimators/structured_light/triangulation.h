#pragma once
// Camera-projector triangulation in the camera frame (OpenCV axes, metres).
//
// Columns only (ray-surface): the projector pixels of one (distorted) column u form a
// curved sheet of rays, a plane only without distortion. The camera ray is intersected
// with the plane through the projector centre and the two exact projector rays of
// (u, v - 0.5) and (u, v + 0.5), v being the projector row where the current point
// projects (starting at cy); the point is re-projected and the plane re-fitted until v
// moves less than 1e-6 px (one step without distortion). Each projector ray is the exact
// inverse of the projector's distortion (sim::CameraModel::ray).
//
// Columns and rows (ray-ray): the point of the camera ray closest to the projector ray of
// (u, v); `gap_m` is the distance between the rays there.

#include "estimators/structured_light/sl_calibration.h"
#include "sim/math.h"

#include <optional>

namespace depthsim::estimators::structured_light {

struct Triangulated {
    sim::Vec3d point_cam;  ///< camera frame, m
    double gap_m = 0.0;    ///< ray-ray: distance between the rays; ray-plane: 0
};

class Triangulator {
  public:
    explicit Triangulator(const SlCalibration& calibration);

    /// The point on the unit camera ray `ray_cam` (from the camera centre) whose projector
    /// column is `u_px`; nullopt if the ray misses the sheet in front of both devices.
    std::optional<Triangulated> from_column(const sim::Vec3d& ray_cam, double u_px) const;
    /// The point on the camera ray closest to the projector ray of (u_px, v_px); nullopt
    /// if the rays are parallel or the point is behind either device.
    std::optional<Triangulated> from_pixel(const sim::Vec3d& ray_cam, double u_px,
                                           double v_px) const;

  private:
    const SlCalibration& m_cal;
    sim::Mat3d m_rotation;  // camera_from_projector, linear part
    sim::Vec3d m_centre;    // projector centre in the camera frame
    sim::Affine3d m_projector_from_camera;
};

}  // namespace depthsim::estimators::structured_light
