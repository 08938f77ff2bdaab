#include "estimators/multiview/plane_sweep.h"

#include "sim/error.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace depthsim::estimators {

namespace {

using sim::Vec2d;
using sim::Vec3d;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kInfCost = std::numeric_limits<double>::infinity();
// A plane nearly parallel to the optical axis never crosses it in front of the camera;
// its depth along the axis is undefined.
constexpr double kMinNormalZ = 0.1;

template <typename F>
void for_rows(int height, const F& f) {
    tbb::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y < r.end(); ++y) f(y);
    });
}

// Window sums of `in` over (2r + 1)^2 pixels, in place of `out`; NaN within r of the
// border (the window would leave the image). Separable prefix sums per row, then per
// column, each a sequential loop: the same values whatever the thread count.
void box_sum(const std::vector<double>& in, int width, int height, int r, std::vector<double>& out,
             std::vector<double>& scratch) {
    scratch.assign(in.size(), std::numeric_limits<double>::quiet_NaN());
    out.assign(in.size(), std::numeric_limits<double>::quiet_NaN());
    for_rows(height, [&](int y) {
        const double* row = in.data() + static_cast<std::size_t>(y) * width;
        double* dst = scratch.data() + static_cast<std::size_t>(y) * width;
        double sum = 0.0;
        for (int x = 0; x < std::min(2 * r + 1, width); ++x) sum += row[x];
        for (int x = r; x + r < width; ++x) {
            dst[x] = sum;
            if (x + r + 1 < width) sum += row[x + r + 1] - row[x - r];
        }
    });
    tbb::parallel_for(tbb::blocked_range<int>(0, width, 16), [&](const tbb::blocked_range<int>& c) {
        for (int x = c.begin(); x < c.end(); ++x) {
            const auto at = [&](int y) { return static_cast<std::size_t>(y) * width + x; };
            double sum = 0.0;
            for (int y = 0; y < std::min(2 * r + 1, height); ++y) sum += scratch[at(y)];
            for (int y = r; y + r < height; ++y) {
                out[at(y)] = sum;
                if (y + r + 1 < height) sum += scratch[at(y + r + 1)] - scratch[at(y - r)];
            }
        }
    });
}

// Bilinear sample with pixel centres at integer coordinates; NaN outside the image or
// next to missing data.
float bilinear(const std::vector<float>& image, int width, int height, const Vec2d& uv) {
    const double x0 = std::floor(uv.x());
    const double y0 = std::floor(uv.y());
    if (!(x0 >= 0.0 && y0 >= 0.0 && x0 + 1.0 <= width - 1 && y0 + 1.0 <= height - 1)) {
        return kNaN;
    }
    const double fx = uv.x() - x0;
    const double fy = uv.y() - y0;
    const std::size_t i = static_cast<std::size_t>(y0) * width + static_cast<std::size_t>(x0);
    const double a = image[i], b = image[i + 1], c = image[i + width], d = image[i + width + 1];
    return static_cast<float>((a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy);
}

void check(const std::vector<CalibratedView>& views, std::size_t reference,
           const PlaneSweepOptions& o) {
    if (views.size() < 2) {
        throw sim::UsageError(
            fmt::format("plane sweep needs at least 2 views, got {}", views.size()));
    }
    if (reference >= views.size()) {
        throw sim::UsageError(
            fmt::format("--reference: must be in [0, {}], got {}", views.size() - 1, reference));
    }
    for (std::size_t v = 0; v < views.size(); ++v) {
        const CalibratedView& view = views[v];
        if (view.image.size() !=
            static_cast<std::size_t>(view.model.width()) * view.model.height()) {
            throw sim::UsageError(fmt::format("view {}: image has {} values, camera is {}x{}", v,
                                              view.image.size(), view.model.width(),
                                              view.model.height()));
        }
    }
    if (!(o.depth_min_m > 0.0 && o.depth_max_m > o.depth_min_m && std::isfinite(o.depth_max_m))) {
        throw sim::UsageError(fmt::format(
            "--depth-min, --depth-max: must satisfy 0 < min < max < inf, got {:g}, {:g}",
            o.depth_min_m, o.depth_max_m));
    }
    if (o.planes < 3 || o.planes > 4096) {
        throw sim::UsageError(fmt::format("--planes: must be in [3, 4096], got {}", o.planes));
    }
    if (o.window_radius < 0 || o.window_radius > 32) {
        throw sim::UsageError(
            fmt::format("--window-radius: must be in [0, 32], got {}", o.window_radius));
    }
    if (o.cost == SweepCost::kNcc && o.window_radius < 1) {
        throw sim::UsageError("--window-radius: NCC needs a window radius of at least 1");
    }
    if (o.normals.empty()) throw sim::UsageError("--normal: at least one plane normal is needed");
    for (const Vec3d& n : o.normals) {
        const double norm = n.norm();
        if (!(norm > 0.0) || !n.allFinite() || std::fabs(n.z()) / norm < kMinNormalZ) {
            throw sim::UsageError(fmt::format(
                "--normal: ({:g}, {:g}, {:g}) must be finite with |z| >= {:g} of its length (the "
                "plane must cross the optical axis)",
                n.x(), n.y(), n.z(), kMinNormalZ));
        }
    }
}

// The best plane of one normal's sweep at every pixel, with its neighbours' costs.
struct Sweep {
    std::vector<double> best, prev, next, last;
    std::vector<int> index;
    explicit Sweep(std::size_t n)
        : best(n, kInfCost),
          prev(n, kInfCost),
          next(n, kInfCost),
          last(n, kInfCost),
          index(n, -1) {}
    void update(std::size_t p, int k, double c) {
        if (index[p] == k - 1 && k > 0) next[p] = c;
        if (c < best[p]) {
            best[p] = c;
            prev[p] = last[p];
            next[p] = kInfCost;
            index[p] = k;
        }
        last[p] = c;
    }
};

}  // namespace

PlaneSweepResult plane_sweep(const std::vector<CalibratedView>& views, std::size_t reference,
                             const PlaneSweepOptions& o) {
    check(views, reference, o);
    const CalibratedView& ref = views[reference];
    const int width = ref.model.width();
    const int height = ref.model.height();
    const std::size_t n = static_cast<std::size_t>(width) * height;
    const int r = o.window_radius;
    const double window = static_cast<double>((2 * r + 1) * (2 * r + 1));
    const std::vector<Vec3d>& rays = ref.model.pixel_rays();

    // Reference window statistics, once.
    std::vector<double> ref_values(n), ref_sq(n), sum_r, sum_rr, scratch;
    for (std::size_t p = 0; p < n; ++p) {
        ref_values[p] = ref.image[p];
        ref_sq[p] = ref_values[p] * ref_values[p];
    }
    box_sum(ref_values, width, height, r, sum_r, scratch);
    box_sum(ref_sq, width, height, r, sum_rr, scratch);

    const double inv_near = 1.0 / o.depth_min_m;
    const double inv_far = 1.0 / o.depth_max_m;
    const double step = (inv_near - inv_far) / (o.planes - 1);

    std::vector<Sweep> sweeps;
    std::vector<Vec3d> normals;
    for (const Vec3d& given : o.normals) {
        Vec3d unit = given.normalized();
        if (unit.z() < 0.0) unit = -unit;
        normals.push_back(unit);
        sweeps.emplace_back(n);
    }
    std::vector<sim::Affine3d> view_from_ref(views.size());
    for (std::size_t v = 0; v < views.size(); ++v) {
        view_from_ref[v] =
            views[v].world_from_camera.inverse(Eigen::Isometry) * ref.world_from_camera;
    }

    std::vector<double> warped(n), prod(n), sq(n), nan_count(n), absdiff(n);
    std::vector<double> sum_w, sum_ww, sum_rw, sum_nan, sum_abs;
    std::vector<double> cost_sum(n), cost_views(n);
    for (std::size_t s = 0; s < normals.size(); ++s) {
        const Vec3d& normal = normals[s];
        for (int k = 0; k < o.planes; ++k) {
            // The plane through the axis point at depth 1 / inverse_depth.
            const double plane_d = normal.z() / (inv_far + k * step);
            std::fill(cost_sum.begin(), cost_sum.end(), 0.0);
            std::fill(cost_views.begin(), cost_views.end(), 0.0);
            for (std::size_t v = 0; v < views.size(); ++v) {
                if (v == reference) continue;
                const CalibratedView& view = views[v];
                const sim::Affine3d& t = view_from_ref[v];
                for_rows(height, [&](int y) {
                    for (int x = 0; x < width; ++x) {
                        const std::size_t p = static_cast<std::size_t>(y) * width + x;
                        const Vec3d& ray = rays[p];
                        const double along = normal.dot(ray);
                        float value = kNaN;
                        if (along > 0.0) {
                            const Vec3d point = t * (ray * (plane_d / along));
                            if (const auto uv = view.model.project(point)) {
                                value = bilinear(view.image, view.model.width(),
                                                 view.model.height(), *uv);
                            }
                        }
                        const bool missing = !std::isfinite(value);
                        const double w = missing ? 0.0 : value;
                        warped[p] = w;
                        sq[p] = w * w;
                        prod[p] = w * ref_values[p];
                        absdiff[p] = missing ? 0.0 : std::fabs(w - ref_values[p]);
                        nan_count[p] = missing ? 1.0 : 0.0;
                    }
                });
                box_sum(nan_count, width, height, r, sum_nan, scratch);
                if (o.cost == SweepCost::kNcc) {
                    box_sum(warped, width, height, r, sum_w, scratch);
                    box_sum(sq, width, height, r, sum_ww, scratch);
                    box_sum(prod, width, height, r, sum_rw, scratch);
                } else {
                    box_sum(absdiff, width, height, r, sum_abs, scratch);
                }
                for_rows(height, [&](int y) {
                    for (int x = 0; x < width; ++x) {
                        const std::size_t p = static_cast<std::size_t>(y) * width + x;
                        if (!(sum_nan[p] == 0.0)) continue;  // NaN at the border, or missing data
                        double c;
                        if (o.cost == SweepCost::kNcc) {
                            const double var_r = sum_rr[p] - sum_r[p] * sum_r[p] / window;
                            const double var_w = sum_ww[p] - sum_w[p] * sum_w[p] / window;
                            const double cov = sum_rw[p] - sum_r[p] * sum_w[p] / window;
                            const double denom =
                                std::sqrt(std::max(var_r, 0.0) * std::max(var_w, 0.0));
                            c = denom > 0.0 ? 1.0 - cov / denom : 1.0;
                        } else {
                            c = sum_abs[p] / window;
                        }
                        cost_sum[p] += c;
                        cost_views[p] += 1.0;
                    }
                });
            }
            Sweep& sweep = sweeps[s];
            for_rows(height, [&](int y) {
                for (int x = 0; x < width; ++x) {
                    const std::size_t p = static_cast<std::size_t>(y) * width + x;
                    const double c = cost_views[p] > 0.0 ? cost_sum[p] / cost_views[p] : kInfCost;
                    sweep.update(p, k, c);
                }
            });
        }
    }

    PlaneSweepResult out;
    out.width = width;
    out.height = height;
    out.depth_m.assign(n, std::numeric_limits<float>::infinity());
    out.cost.assign(n, kNaN);
    out.normal_index.assign(n, 0);
    out.invalid.assign(n, static_cast<std::uint32_t>(SweepInvalid::kNoViews));
    for_rows(height, [&](int y) {
        for (int x = 0; x < width; ++x) {
            const std::size_t p = static_cast<std::size_t>(y) * width + x;
            std::size_t s_best = 0;
            for (std::size_t s = 1; s < sweeps.size(); ++s) {
                if (sweeps[s].best[p] < sweeps[s_best].best[p]) s_best = s;
            }
            const Sweep& sweep = sweeps[s_best];
            out.normal_index[p] = static_cast<std::uint32_t>(s_best);
            if (!(sweep.best[p] < kInfCost)) continue;
            out.cost[p] = static_cast<float>(sweep.best[p]);
            const double ref_var = (sum_rr[p] - sum_r[p] * sum_r[p] / window) / window;
            SweepInvalid reason = SweepInvalid::kValid;
            const int k = sweep.index[p];
            if (!(std::sqrt(std::max(ref_var, 0.0)) >= o.min_texture)) {
                reason = SweepInvalid::kTextureless;
            } else if (sweep.best[p] > o.max_cost) {
                reason = SweepInvalid::kHighCost;
            } else if (k == 0 || k == o.planes - 1 || !(sweep.prev[p] < kInfCost) ||
                       !(sweep.next[p] < kInfCost)) {
                reason = SweepInvalid::kAtBoundary;
            }
            out.invalid[p] = static_cast<std::uint32_t>(reason);
            if (reason != SweepInvalid::kValid) continue;
            // Parabola through (k-1, k, k+1); its vertex is the refined plane.
            const double a = sweep.prev[p], b = sweep.best[p], c = sweep.next[p];
            const double curvature = a - 2.0 * b + c;
            const double delta =
                curvature > 0.0 ? std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5) : 0.0;
            const double inverse_depth = inv_far + (k + delta) * step;
            const Vec3d& normal = normals[s_best];
            const Vec3d& ray = rays[p];
            const double along = normal.dot(ray);
            const double depth = ray.z() * (normal.z() / inverse_depth) / along;
            out.depth_m[p] = static_cast<float>(depth);
        }
    });
    return out;
}

}  // namespace depthsim::estimators
