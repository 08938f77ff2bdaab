#include "sensors/stereo/stereo_masks.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>

namespace depthsim::sensors {

using sim::Vec3d;

std::vector<float> rectified_disparity(std::span<const Vec3d> points_cam, double focal_px,
                                       double baseline_m) {
    std::vector<float> out(points_cam.size(), sim::kInfF);
    for (std::size_t i = 0; i < points_cam.size(); ++i) {
        const Vec3d& p = points_cam[i];
        if (p.allFinite() && p.z() > 0.0)
            out[i] = static_cast<float>(focal_px * baseline_m / p.z());
    }
    return out;
}

std::vector<float> visibility_mask(const sim::Scene& scene, std::span<const Vec3d> points_cam,
                                   const sim::Affine3d& world_from_a, const sim::CameraModel& b,
                                   const sim::Affine3d& world_from_b) {
    const sim::Affine3d b_from_world = world_from_b.inverse(Eigen::Isometry);
    const Vec3d centre_b = world_from_b.translation();
    std::vector<float> out(points_cam.size(), 0.0f);
    const double w = b.width(), h = b.height();
    // Rows are independent and each pixel's value is a pure function of its point, so
    // the split does not change the result.
    sim::parallel_for(tbb::blocked_range<std::size_t>(0, points_cam.size(), 1024),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              if (!points_cam[i].allFinite()) continue;
                              const Vec3d p = world_from_a * points_cam[i];
                              const auto uv = b.project(b_from_world * p);
                              if (!uv || !(uv->x() >= -0.5 && uv->x() < w - 0.5 &&
                                           uv->y() >= -0.5 && uv->y() < h - 0.5)) {
                                  continue;
                              }
                              const Vec3d to_b = centre_b - p;
                              const double length = to_b.norm();
                              if (!(length > 0.0)) continue;
                              // Embree intersects in float: a ray starting on a surface can hit it
                              // again within ~1e-7 of the coordinates' magnitude; 1e-5 leaves a
                              // factor 100.
                              const double scale = std::max(
                                  {1.0, p.cwiseAbs().maxCoeff(), centre_b.cwiseAbs().maxCoeff()});
                              const double margin = 1e-5 * scale / length;
                              if (margin >= 0.5) continue;
                              const sim::Ray ray{p, to_b, margin, 1.0 - margin};
                              out[i] = scene.occluded(ray) ? 0.0f : 1.0f;
                          }
                      });
    return out;
}

std::vector<float> discontinuity_mask(std::span<const float> disparity, int width, int height,
                                      double gap_px, int width_px) {
    DS_CHECK(disparity.size() == static_cast<std::size_t>(width) * height, "size {}",
             disparity.size());
    DS_CHECK(width_px >= 1 && width_px % 2 == 1, "width_px {}", width_px);
    const auto jump = [&](float a, float b) {
        const bool fa = std::isfinite(a), fb = std::isfinite(b);
        if (fa != fb) return true;
        return fa && std::fabs(static_cast<double>(a) - b) > gap_px;
    };
    std::vector<unsigned char> edge(disparity.size(), 0);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * width + x;
            if (x + 1 < width && jump(disparity[i], disparity[i + 1])) edge[i] = edge[i + 1] = 1;
            if (y + 1 < height && jump(disparity[i], disparity[i + width])) {
                edge[i] = edge[i + width] = 1;
            }
        }
    }
    // Separable dilation by the square window: rows, then columns.
    const int r = width_px / 2;
    std::vector<unsigned char> rows(edge.size(), 0);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            if (!edge[static_cast<std::size_t>(y) * width + x]) continue;
            for (int k = std::max(0, x - r); k <= std::min(width - 1, x + r); ++k) {
                rows[static_cast<std::size_t>(y) * width + k] = 1;
            }
        }
    }
    std::vector<float> out(edge.size(), 0.0f);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            if (!rows[static_cast<std::size_t>(y) * width + x]) continue;
            for (int k = std::max(0, y - r); k <= std::min(height - 1, y + r); ++k) {
                out[static_cast<std::size_t>(k) * width + x] = 1.0f;
            }
        }
    }
    return out;
}

}  // namespace depthsim::sensors
