#pragma once
// The benchmark's baselines: the camera's rays traced with raw Embree calls on the
// RTCScene that sim::RayTracer built, doing nothing but writing each ray's t. The
// rays are converted to float once, exactly as sim::RayTracer converts sim::Ray, so
// the baselines trace bit-identical rays to depthsim's render_ground_truth.

#include "sim/camera_model.h"
#include "sim/math.h"

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace depthsim::bench {

/// Every pixel's primary ray in Embree's float precision, row-major.
struct FloatRays {
    int width = 0;
    int height = 0;
    float origin[3] = {0.0f, 0.0f, 0.0f};    // world frame, the camera centre
    std::vector<float> dir_x, dir_y, dir_z;  // world frame, unit before rounding to float
    std::vector<std::uint8_t> valid;         // 0 where the lens maps no ray onto the pixel
    std::size_t valid_count = 0;
};

/// The rays render_ground_truth traces: world_from_camera's rotation times model.pixel_rays(),
/// in double, then rounded to float component by component.
FloatRays make_float_rays(const sim::CameraModel& model, const sim::Affine3d& world_from_camera);

/// How the baseline hands rays to Embree.
enum class RawMethod {
    kPacket8,       // rtcIntersect8 on 2x4 pixel blocks
    kPacket16,      // rtcIntersect16 on 4x4 pixel blocks
    kStream,        // rtcIntersect1M, coherent, one call per 16x16 tile, row-major rays
    kStreamBlocks,  // the same, rays ordered in 4x4 blocks
    kSingle,        // rtcIntersect1, one ray at a time
};

std::string_view raw_method_name(RawMethod method);

/// Embree's version and which packet widths this CPU runs natively, for the report.
std::string embree_description(void* native_scene);

/// Traces every valid ray of `rays` on `native_scene` (RayTracer::native_scene()) over
/// render_ground_truth's 16x16 tile grid with tbb::parallel_for, writing t into `t` (+inf on a
/// miss) and, if `instance` is not empty, Embree's instance id (kNoId on a miss).
/// Invalid pixels are left untouched.
void trace_raw(void* native_scene, const FloatRays& rays, RawMethod method, std::span<float> t,
               std::span<std::uint32_t> instance = {});

}  // namespace depthsim::bench
