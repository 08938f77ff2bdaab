#include "estimators/multiview/plane_sweep.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>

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
    sim::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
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
    sim::parallel_for(tbb::blocked_range<int>(0, width, 16), [&](const tbb::blocked_range<int>& c) {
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

// What every plane of the sweep reads: the reference view's rays and window sums, the
// other views' poses, the inverse-depth spacing of the planes and the unit normals.
struct SweepSetup {
    int width = 0;
    int height = 0;
    std::size_t n = 0;    // pixels
    int r = 0;            // window radius
    double window = 0.0;  // pixels in a window
    const std::vector<Vec3d>* rays = nullptr;
    std::vector<double> ref_values, sum_r, sum_rr;  // reference values and window sums
    std::vector<sim::Affine3d> view_from_ref;
    double inv_far = 0.0;        // 1 / depth_max_m
    double step = 0.0;           // inverse depth between planes
    std::vector<Vec3d> normals;  // unit, z >= 0
};

SweepSetup setup_sweep(const std::vector<CalibratedView>& views, std::size_t reference,
                       const PlaneSweepOptions& o) {
    const CalibratedView& ref = views[reference];
    SweepSetup setup;
    setup.width = ref.model.width();
    setup.height = ref.model.height();
    setup.n = static_cast<std::size_t>(setup.width) * setup.height;
    setup.r = o.window_radius;
    setup.window = static_cast<double>((2 * setup.r + 1) * (2 * setup.r + 1));
    setup.rays = &ref.model.pixel_rays();
    // Reference window statistics, once.
    std::vector<double> ref_sq(setup.n), scratch;
    setup.ref_values.resize(setup.n);
    for (std::size_t p = 0; p < setup.n; ++p) {
        setup.ref_values[p] = ref.image[p];
        ref_sq[p] = setup.ref_values[p] * setup.ref_values[p];
    }
    box_sum(setup.ref_values, setup.width, setup.height, setup.r, setup.sum_r, scratch);
    box_sum(ref_sq, setup.width, setup.height, setup.r, setup.sum_rr, scratch);
    for (const CalibratedView& view : views) {
        setup.view_from_ref.push_back(view.world_from_camera.inverse(Eigen::Isometry) *
                                      ref.world_from_camera);
    }
    const double inv_near = 1.0 / o.depth_min_m;
    setup.inv_far = 1.0 / o.depth_max_m;
    setup.step = (inv_near - setup.inv_far) / (o.planes - 1);
    for (const Vec3d& given : o.normals) {
        Vec3d unit = given.normalized();
        if (unit.z() < 0.0) unit = -unit;
        setup.normals.push_back(unit);
    }
    return setup;
}

// The buffers of one view's matching cost at one plane, reused for every plane.
struct CostBuffers {
    std::vector<double> warped, prod, sq, nan_count, absdiff;
    std::vector<double> sum_w, sum_ww, sum_rw, sum_nan, sum_abs, scratch;
    std::vector<double> cost_sum, cost_views;  // over the views that see the window
    explicit CostBuffers(std::size_t n)
        : warped(n), prod(n), sq(n), nan_count(n), absdiff(n), cost_sum(n), cost_views(n) {}
};

// Warps `view` onto the reference through the plane n . X = plane_d: per reference
// pixel, the value the view sees where the pixel's ray meets the plane (0 and counted
// missing where it sees none), with its square, its product with the reference value
// and its absolute difference from it.
void warp_view(const SweepSetup& setup, const CalibratedView& view, const sim::Affine3d& t,
               const Vec3d& normal, double plane_d, CostBuffers& b) {
    for_rows(setup.height, [&](int y) {
        for (int x = 0; x < setup.width; ++x) {
            const std::size_t p = static_cast<std::size_t>(y) * setup.width + x;
            const Vec3d& ray = (*setup.rays)[p];
            const double along = normal.dot(ray);
            float value = kNaN;
            if (along > 0.0) {
                const Vec3d point = t * (ray * (plane_d / along));
                if (const auto uv = view.model.project(point)) {
                    value = bilinear(view.image, view.model.width(), view.model.height(), *uv);
                }
            }
            const bool missing = !std::isfinite(value);
            const double w = missing ? 0.0 : value;
            b.warped[p] = w;
            b.sq[p] = w * w;
            b.prod[p] = w * setup.ref_values[p];
            b.absdiff[p] = missing ? 0.0 : std::fabs(w - setup.ref_values[p]);
            b.nan_count[p] = missing ? 1.0 : 0.0;
        }
    });
}

// Adds the warped view's window cost to every pixel whose window it sees whole.
void add_view_cost(const SweepSetup& setup, SweepCost cost, CostBuffers& b) {
    box_sum(b.nan_count, setup.width, setup.height, setup.r, b.sum_nan, b.scratch);
    if (cost == SweepCost::kNcc) {
        box_sum(b.warped, setup.width, setup.height, setup.r, b.sum_w, b.scratch);
        box_sum(b.sq, setup.width, setup.height, setup.r, b.sum_ww, b.scratch);
        box_sum(b.prod, setup.width, setup.height, setup.r, b.sum_rw, b.scratch);
    } else {
        box_sum(b.absdiff, setup.width, setup.height, setup.r, b.sum_abs, b.scratch);
    }
    for_rows(setup.height, [&](int y) {
        for (int x = 0; x < setup.width; ++x) {
            const std::size_t p = static_cast<std::size_t>(y) * setup.width + x;
            if (!(b.sum_nan[p] == 0.0)) continue;  // NaN at the border, or missing data
            double c;
            if (cost == SweepCost::kNcc) {
                const double var_r =
                    setup.sum_rr[p] - setup.sum_r[p] * setup.sum_r[p] / setup.window;
                const double var_w = b.sum_ww[p] - b.sum_w[p] * b.sum_w[p] / setup.window;
                const double cov = b.sum_rw[p] - setup.sum_r[p] * b.sum_w[p] / setup.window;
                const double denom = std::sqrt(std::max(var_r, 0.0) * std::max(var_w, 0.0));
                c = denom > 0.0 ? 1.0 - cov / denom : 1.0;
            } else {
                c = b.sum_abs[p] / setup.window;
            }
            b.cost_sum[p] += c;
            b.cost_views[p] += 1.0;
        }
    });
}

// Plane k of normal `normal`: the mean cost over the other views at every pixel, into
// the normal's sweep.
void sweep_plane(const SweepSetup& setup, const std::vector<CalibratedView>& views,
                 std::size_t reference, const PlaneSweepOptions& o, const Vec3d& normal, int k,
                 CostBuffers& b, Sweep& sweep) {
    // The plane through the axis point at depth 1 / inverse_depth.
    const double plane_d = normal.z() / (setup.inv_far + k * setup.step);
    std::fill(b.cost_sum.begin(), b.cost_sum.end(), 0.0);
    std::fill(b.cost_views.begin(), b.cost_views.end(), 0.0);
    for (std::size_t v = 0; v < views.size(); ++v) {
        if (v == reference) continue;
        warp_view(setup, views[v], setup.view_from_ref[v], normal, plane_d, b);
        add_view_cost(setup, o.cost, b);
    }
    for_rows(setup.height, [&](int y) {
        for (int x = 0; x < setup.width; ++x) {
            const std::size_t p = static_cast<std::size_t>(y) * setup.width + x;
            const double c = b.cost_views[p] > 0.0 ? b.cost_sum[p] / b.cost_views[p] : kInfCost;
            sweep.update(p, k, c);
        }
    });
}

// Why pixel p of the winning sweep has no depth (kValid if it has one).
SweepInvalid invalid_reason(const SweepSetup& setup, const PlaneSweepOptions& o, const Sweep& sweep,
                            std::size_t p) {
    const double ref_var =
        (setup.sum_rr[p] - setup.sum_r[p] * setup.sum_r[p] / setup.window) / setup.window;
    const int k = sweep.index[p];
    if (!(std::sqrt(std::max(ref_var, 0.0)) >= o.min_texture)) return SweepInvalid::kTextureless;
    if (sweep.best[p] > o.max_cost) return SweepInvalid::kHighCost;
    if (k == 0 || k == o.planes - 1 || !(sweep.prev[p] < kInfCost) || !(sweep.next[p] < kInfCost)) {
        return SweepInvalid::kAtBoundary;
    }
    return SweepInvalid::kValid;
}

// Pixel p's depth along the reference axis from its winning plane k of `sweep`.
double refined_depth(const SweepSetup& setup, const Sweep& sweep, const Vec3d& normal,
                     std::size_t p) {
    // Parabola through (k-1, k, k+1); its vertex is the refined plane.
    const double a = sweep.prev[p], b = sweep.best[p], c = sweep.next[p];
    const double curvature = a - 2.0 * b + c;
    const double delta = curvature > 0.0 ? std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5) : 0.0;
    const double inverse_depth = setup.inv_far + (sweep.index[p] + delta) * setup.step;
    const Vec3d& ray = (*setup.rays)[p];
    const double along = normal.dot(ray);
    return ray.z() * (normal.z() / inverse_depth) / along;
}

// The winner over every normal's sweep at every pixel, refined, with its reason.
PlaneSweepResult select_planes(const SweepSetup& setup, const PlaneSweepOptions& o,
                               const std::vector<Sweep>& sweeps) {
    PlaneSweepResult out;
    out.width = setup.width;
    out.height = setup.height;
    out.depth_m.assign(setup.n, std::numeric_limits<float>::infinity());
    out.cost.assign(setup.n, kNaN);
    out.normal_index.assign(setup.n, 0);
    out.invalid.assign(setup.n, static_cast<std::uint32_t>(SweepInvalid::kNoViews));
    for_rows(setup.height, [&](int y) {
        for (int x = 0; x < setup.width; ++x) {
            const std::size_t p = static_cast<std::size_t>(y) * setup.width + x;
            std::size_t s_best = 0;
            for (std::size_t s = 1; s < sweeps.size(); ++s) {
                if (sweeps[s].best[p] < sweeps[s_best].best[p]) s_best = s;
            }
            const Sweep& sweep = sweeps[s_best];
            out.normal_index[p] = static_cast<std::uint32_t>(s_best);
            if (!(sweep.best[p] < kInfCost)) continue;
            out.cost[p] = static_cast<float>(sweep.best[p]);
            const SweepInvalid reason = invalid_reason(setup, o, sweep, p);
            out.invalid[p] = static_cast<std::uint32_t>(reason);
            if (reason != SweepInvalid::kValid) continue;
            out.depth_m[p] =
                static_cast<float>(refined_depth(setup, sweep, setup.normals[s_best], p));
        }
    });
    return out;
}

}  // namespace

PlaneSweepResult plane_sweep(const std::vector<CalibratedView>& views, std::size_t reference,
                             const PlaneSweepOptions& o) {
    check(views, reference, o);
    const SweepSetup setup = setup_sweep(views, reference, o);
    std::vector<Sweep> sweeps;
    for (std::size_t s = 0; s < setup.normals.size(); ++s) sweeps.emplace_back(setup.n);
    CostBuffers buffers(setup.n);
    for (std::size_t s = 0; s < setup.normals.size(); ++s) {
        for (int k = 0; k < o.planes; ++k) {
            sweep_plane(setup, views, reference, o, setup.normals[s], k, buffers, sweeps[s]);
        }
    }
    return select_planes(setup, o, sweeps);
}

}  // namespace depthsim::estimators
