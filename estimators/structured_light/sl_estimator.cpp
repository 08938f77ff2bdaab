#include "estimators/structured_light/sl_estimator.h"

#include "estimators/structured_light/triangulation.h"
#include "sim/error.h"
#include "sim/parallel.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>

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

void check_planes(std::span<const std::span<const float>> planes, const SlCalibration& cal) {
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
}

// The decoded projector coordinates of every pixel and why a pixel has none.
struct Decoded {
    GrayDecoding gray;
    PhaseLayout phase;
    std::vector<float> u, v;  // projector column and row coordinates, px
    bool ray_ray = false;     // rows decoded and used: triangulate ray-ray
};

Decoded decode(std::span<const std::span<const float>> planes, const SlCalibration& cal,
               const SlEstimatorOptions& options) {
    const int width = cal.camera.width();
    const int height = cal.camera.height();
    const GrayLayout layout = gray_layout(cal.patterns);
    if (layout.columns.bits.empty()) {
        throw sim::Error("the pattern stack has no Gray-code columns (gray.col.*) to decode");
    }
    Decoded d;
    d.gray = decode_gray(planes, width, height, layout, cal.noise, options.gray);
    d.phase = phase_layout(cal.patterns);
    d.u = axis_coordinate(planes, width, height, d.phase.columns, d.gray.columns.index, cal,
                          options, true, d.gray.reason);
    d.v = axis_coordinate(planes, width, height, d.phase.rows, d.gray.rows.index, cal, options,
                          false, d.gray.reason);
    d.ray_ray = options.use_rows && !d.gray.rows.index.empty();
    return d;
}

// Triangulates every decoded pixel into z, marking the pixels without an intersection.
void triangulate(const SlCalibration& cal, Decoded& d, std::span<float> z) {
    const Triangulator triangulator(cal);
    const std::vector<sim::Vec3d>& rays = cal.camera.pixel_rays();
    std::vector<DecodeReason>& reason = d.gray.reason;
    sim::parallel_for(tbb::blocked_range<std::size_t>(0, z.size(), 1024), [&](const auto& r) {
        for (std::size_t p = r.begin(); p != r.end(); ++p) {
            if (reason[p] != DecodeReason::kValid) continue;
            if (!std::isfinite(d.u[p]) || !rays[p].allFinite()) {
                reason[p] = DecodeReason::kNoIntersection;
                continue;
            }
            const std::optional<Triangulated> t =
                d.ray_ray && std::isfinite(d.v[p])
                    ? triangulator.from_pixel(rays[p], d.u[p], d.v[p])
                    : triangulator.from_column(rays[p], d.u[p]);
            if (!t) {
                reason[p] = DecodeReason::kNoIntersection;
                continue;
            }
            z[p] = static_cast<float>(t->point_cam.z());
        }
    });
}

// Adds the channels after Z (sl_estimator.h) and clears Z where invalid; returns the
// number of valid pixels.
std::size_t add_decoding(const Decoded& d, std::span<float> z, sim::Frame& out) {
    const std::size_t n = z.size();
    auto pu = out.add_float("proj.u", "px", "decoded projector column coordinate", kNaN);
    auto pv = out.add_float("proj.v", "px", "decoded projector row coordinate", kNaN);
    auto valid = out.add_uint("valid", "", "1 where Z is valid");
    auto reason = out.add_uint("decode.reason", "",
                               "0 valid, 1 low contrast (shadow), 2 ambiguous bit, 3 out of "
                               "range, 4 low fringe modulation, 5 phase/Gray mismatch, 6 no "
                               "intersection");
    std::size_t valid_count = 0;
    for (std::size_t p = 0; p < n; ++p) {
        reason[p] = static_cast<std::uint32_t>(d.gray.reason[p]);
        valid[p] = d.gray.reason[p] == DecodeReason::kValid ? 1u : 0u;
        valid_count += valid[p];
        if (valid[p] == 0) z[p] = kNaN;
        pu[p] = valid[p] != 0 ? d.u[p] : kNaN;
        pv[p] = valid[p] != 0 && d.ray_ray ? d.v[p] : kNaN;
    }
    out.add(sim::Channel{"proj.col", "px", "Gray-code projector column index (NaN: refused)",
                         index_plane(d.gray.columns.index, n)});
    out.add(sim::Channel{"proj.row", "px", "Gray-code projector row index (NaN: refused)",
                         d.gray.rows.index.empty() ? std::vector<float>(n, kNaN)
                                                   : index_plane(d.gray.rows.index, n)});
    return valid_count;
}

void describe(const Decoded& d, const SlEstimatorOptions& options, std::size_t valid_count,
              sim::Frame& out) {
    nlohmann::json& meta = out.metadata();
    meta["sensor_type"] = "structured_light_estimate";
    meta["width"] = out.width();
    meta["height"] = out.height();
    meta["estimator"] = {
        {"method", "gray_code+phase_shift"},
        {"triangulation",
         d.ray_ray ? "ray-ray (ray-sheet where the row is refused)" : "ray-sheet (columns)"},
        {"phase_columns", !d.phase.columns.periods.empty() && options.use_phase},
        {"phase_rows", !d.phase.rows.periods.empty() && options.use_phase},
        {"options", options_json(options)}};
    const std::size_t n = out.pixel_count();
    meta["statistics"] = {
        {"valid_pixels", valid_count},
        {"valid_fraction", static_cast<double>(valid_count) / static_cast<double>(n)}};
}

}  // namespace

sim::Frame estimate_structured_light(std::span<const std::span<const float>> planes,
                                     const SlCalibration& cal, const SlEstimatorOptions& options) {
    check_planes(planes, cal);
    Decoded decoded = decode(planes, cal, options);
    sim::Frame out(cal.camera.width(), cal.camera.height());
    auto z =
        out.add_float("Z", "m", "camera z-depth of the triangulated point (NaN: invalid)", kNaN);
    triangulate(cal, decoded, z);
    const std::size_t valid_count = add_decoding(decoded, z, out);
    describe(decoded, options, valid_count, out);
    return out;
}

}  // namespace depthsim::estimators::structured_light
