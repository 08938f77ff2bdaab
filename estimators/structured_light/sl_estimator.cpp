#include "estimators/structured_light/sl_estimator.h"

#include "estimators/structured_light/triangulation.h"
#include "sim/error.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>

namespace depthsim::estimators::structured_light {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::vector<float> index_plane(const std::vector<std::int32_t>& index, std::size_t n) {
    std::vector<float> out(n, kNaN);
    for (std::size_t p = 0; p < index.size(); ++p) {
        if (index[p] >= 0) out[p] = static_cast<float>(index[p]);
    }
    return out;
}

// The coordinate of one axis: phase-refined where available, else the Gray index.
std::vector<float> axis_coordinate(std::span<const std::span<const float>> planes, int width,
                                   int height, const PhaseAxisLayout& phase,
                                   const std::vector<std::int32_t>& gray, const SlCalibration& cal,
                                   const SlEstimatorOptions& options, bool primary,
                                   std::vector<DecodeReason>& reason) {
    const std::size_t n = static_cast<std::size_t>(width) * height;
    if (gray.empty()) return std::vector<float>(n, kNaN);
    if (options.use_phase && !phase.periods.empty()) {
        if (primary) {
            return decode_phase(planes, width, height, phase, gray, cal.noise, options.phase,
                                reason);
        }
        // A row whose phase fails is dropped (NaN); the pixel keeps its column.
        std::vector<DecodeReason> row_reason = reason;
        return decode_phase(planes, width, height, phase, gray, cal.noise, options.phase,
                            row_reason);
    }
    return index_plane(gray, n);
}

nlohmann::json options_json(const SlEstimatorOptions& o) {
    return {{"contrast_sigmas", o.gray.contrast_sigmas},
            {"min_contrast_dn", o.gray.min_contrast_dn},
            {"bit_sigmas", o.gray.bit_sigmas},
            {"min_bit_difference_dn", o.gray.min_bit_difference_dn},
            {"modulation_sigmas", o.phase.modulation_sigmas},
            {"max_gray_mismatch_px", o.phase.max_gray_mismatch_px},
            {"use_phase", o.use_phase},
            {"use_rows", o.use_rows}};
}

}  // namespace

sim::Frame estimate_structured_light(std::span<const std::span<const float>> planes,
                                     const SlCalibration& cal, const SlEstimatorOptions& options) {
    const int width = cal.camera.width();
    const int height = cal.camera.height();
    const std::size_t n = static_cast<std::size_t>(width) * height;
    if (planes.size() != cal.patterns.size()) {
        throw sim::Error(fmt::format("{} captured images for a stack of {} patterns", planes.size(),
                                     cal.patterns.size()));
    }
    for (const auto& p : planes) {
        if (p.size() != n)
            throw sim::Error(fmt::format("a captured image is not {}x{}", width, height));
    }
    const GrayLayout layout = gray_layout(cal.patterns);
    if (layout.columns.bits.empty()) {
        throw sim::Error("the pattern stack has no Gray-code columns (gray.col.*) to decode");
    }
    GrayDecoding gray = decode_gray(planes, width, height, layout, cal.noise, options.gray);
    const PhaseLayout phase = phase_layout(cal.patterns);
    const std::vector<float> u = axis_coordinate(
        planes, width, height, phase.columns, gray.columns.index, cal, options, true, gray.reason);
    const std::vector<float> v = axis_coordinate(planes, width, height, phase.rows, gray.rows.index,
                                                 cal, options, false, gray.reason);
    const bool ray_ray = options.use_rows && !gray.rows.index.empty();

    sim::Frame out(width, height);
    auto z =
        out.add_float("Z", "m", "camera z-depth of the triangulated point (NaN: invalid)", kNaN);
    const Triangulator triangulator(cal);
    const std::vector<sim::Vec3d>& rays = cal.camera.pixel_rays();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const auto& r) {
        for (std::size_t p = r.begin(); p != r.end(); ++p) {
            if (gray.reason[p] != DecodeReason::kValid) continue;
            if (!std::isfinite(u[p]) || !rays[p].allFinite()) {
                gray.reason[p] = DecodeReason::kNoIntersection;
                continue;
            }
            const std::optional<Triangulated> t = ray_ray && std::isfinite(v[p])
                                                      ? triangulator.from_pixel(rays[p], u[p], v[p])
                                                      : triangulator.from_column(rays[p], u[p]);
            if (!t) {
                gray.reason[p] = DecodeReason::kNoIntersection;
                continue;
            }
            z[p] = static_cast<float>(t->point_cam.z());
        }
    });
    auto pu = out.add_float("proj.u", "px", "decoded projector column coordinate", kNaN);
    auto pv = out.add_float("proj.v", "px", "decoded projector row coordinate", kNaN);
    auto valid = out.add_uint("valid", "", "1 where Z is valid");
    auto reason = out.add_uint("decode.reason", "",
                               "0 valid, 1 low contrast (shadow), 2 ambiguous bit, 3 out of "
                               "range, 4 low fringe modulation, 5 phase/Gray mismatch, 6 no "
                               "intersection");
    std::size_t valid_count = 0;
    for (std::size_t p = 0; p < n; ++p) {
        reason[p] = static_cast<std::uint32_t>(gray.reason[p]);
        valid[p] = gray.reason[p] == DecodeReason::kValid ? 1u : 0u;
        valid_count += valid[p];
        if (valid[p] == 0) z[p] = kNaN;
        pu[p] = valid[p] != 0 ? u[p] : kNaN;
        pv[p] = valid[p] != 0 && ray_ray ? v[p] : kNaN;
    }
    out.add(sim::Channel{"proj.col", "px", "Gray-code projector column index (NaN: refused)",
                         index_plane(gray.columns.index, n)});
    out.add(sim::Channel{
        "proj.row", "px", "Gray-code projector row index (NaN: refused)",
        gray.rows.index.empty() ? std::vector<float>(n, kNaN) : index_plane(gray.rows.index, n)});
    nlohmann::json& meta = out.metadata();
    meta["sensor_type"] = "structured_light_estimate";
    meta["width"] = width;
    meta["height"] = height;
    meta["estimator"] = {{"method", "gray_code+phase_shift"},
                         {"triangulation", ray_ray ? "ray-ray (ray-sheet where the row is refused)"
                                                   : "ray-sheet (columns)"},
                         {"phase_columns", !phase.columns.periods.empty() && options.use_phase},
                         {"phase_rows", !phase.rows.periods.empty() && options.use_phase},
                         {"options", options_json(options)}};
    meta["statistics"] = {
        {"valid_pixels", valid_count},
        {"valid_fraction", static_cast<double>(valid_count) / static_cast<double>(n)}};
    return out;
}

}  // namespace depthsim::estimators::structured_light
