#pragma once
// OpenCV's published calibration of its left01..14.jpg sample camera
// (tests/data/calibration/opencv_left_intrinsics.yml): a real, strongly distorted lens for
// the ground-truth tests and the rendering benchmarks.

#include "sim/camera_model.h"

namespace depthsim::testing {

inline constexpr int kLeftWidth = 640;
inline constexpr int kLeftHeight = 480;

/// The camera matrix, px.
inline sim::Intrinsics left_intrinsics() {
    return {535.915733961632, 535.915733961632, 342.283154733084, 235.570829097882, 0.0};
}

/// The Brown-Conrady coefficients (k1, k2, p1, p2, k3).
inline sim::Distortion left_distortion() {
    sim::Distortion d;
    d.k1 = -0.266372609096607;
    d.k2 = -0.0385888989223047;
    d.p1 = 0.00178319470428530;
    d.p2 = -0.000281221004411155;
    d.k3 = 0.238391530808785;
    return d;
}

/// The 640x480 camera.
inline sim::CameraModel left_camera() {
    return sim::CameraModel(kLeftWidth, kLeftHeight, left_intrinsics(), left_distortion());
}

}  // namespace depthsim::testing
