#include "estimators/flow/lucas_kanade.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace depthsim::estimators::flow {

namespace {

// Clamped access: the image's border repeats outward.
float pixel(const GreyImage& g, int x, int y) {
    x = std::clamp(x, 0, g.width - 1);
    y = std::clamp(y, 0, g.height - 1);
    return g.pixels[static_cast<std::size_t>(y) * g.width + x];
}

// Bilinear sample at (x, y), pixel centres at integers.
double bilinear(const GreyImage& g, double x, double y) {
    const double fx = std::floor(x), fy = std::floor(y);
    const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
    const double ax = x - fx, ay = y - fy;
    return (1 - ax) * (1 - ay) * pixel(g, x0, y0) + ax * (1 - ay) * pixel(g, x0 + 1, y0) +
           (1 - ax) * ay * pixel(g, x0, y0 + 1) + ax * ay * pixel(g, x0 + 1, y0 + 1);
}

// The next pyramid level: [1 4 6 4 1] / 16 in x and y, then every other pixel.
GreyImage down(const GreyImage& g) {
    static constexpr float kTap[5] = {1.0f / 16, 4.0f / 16, 6.0f / 16, 4.0f / 16, 1.0f / 16};
    GreyImage out;
    out.width = (g.width + 1) / 2;
    out.height = (g.height + 1) / 2;
    out.pixels.resize(static_cast<std::size_t>(out.width) * out.height);
    for (int y = 0; y < out.height; ++y) {
        for (int x = 0; x < out.width; ++x) {
            float sum = 0.0f;
            for (int j = -2; j <= 2; ++j) {
                for (int i = -2; i <= 2; ++i) {
                    sum += kTap[i + 2] * kTap[j + 2] * pixel(g, 2 * x + i, 2 * y + j);
                }
            }
            out.pixels[static_cast<std::size_t>(y) * out.width + x] = sum;
        }
    }
    return out;
}

std::vector<GreyImage> pyramid(const GreyImage& g, int levels) {
    std::vector<GreyImage> out{g};
    for (int l = 0; l < levels && out.back().width > 1 && out.back().height > 1; ++l) {
        out.push_back(down(out.back()));
    }
    return out;
}

// The flow increment at one level for the point p of the first image with guess g; false
// where the window's gradient matrix is too weak.
bool track_level(const GreyImage& first, const GreyImage& second, double px, double py, double gx,
                 double gy, const LucasKanadeOptions& o, double& dx, double& dy) {
    const int r = o.window_radius;
    const int n = (2 * r + 1) * (2 * r + 1);
    // The window's values and gradients, kept per thread (no allocation per pixel).
    thread_local std::vector<double> value, ix, iy;
    value.resize(static_cast<std::size_t>(n));
    ix.resize(value.size());
    iy.resize(value.size());
    double gxx = 0, gxy = 0, gyy = 0;
    std::size_t k = 0;
    for (int j = -r; j <= r; ++j) {
        for (int i = -r; i <= r; ++i, ++k) {
            const double x = px + i, y = py + j;
            value[k] = bilinear(first, x, y);
            ix[k] = 0.5 * (bilinear(first, x + 1, y) - bilinear(first, x - 1, y));
            iy[k] = 0.5 * (bilinear(first, x, y + 1) - bilinear(first, x, y - 1));
            gxx += ix[k] * ix[k];
            gxy += ix[k] * iy[k];
            gyy += iy[k] * iy[k];
        }
    }
    // The smaller eigenvalue of [gxx gxy; gxy gyy], per window pixel.
    const double trace = gxx + gyy;
    const double root = std::sqrt(std::max(0.0, 0.25 * (gxx - gyy) * (gxx - gyy) + gxy * gxy));
    if (!((0.5 * trace - root) / n >= o.min_eigenvalue)) return false;
    const double det = gxx * gyy - gxy * gxy;
    dx = 0.0;
    dy = 0.0;
    for (int it = 0; it < o.iterations; ++it) {
        double bx = 0, by = 0;
        k = 0;
        for (int j = -r; j <= r; ++j) {
            for (int i = -r; i <= r; ++i, ++k) {
                const double diff = value[k] - bilinear(second, px + i + gx + dx, py + j + gy + dy);
                bx += diff * ix[k];
                by += diff * iy[k];
            }
        }
        const double ex = (gyy * bx - gxy * by) / det;
        const double ey = (gxx * by - gxy * bx) / det;
        dx += ex;
        dy += ey;
        if (std::hypot(ex, ey) < o.epsilon_px) break;
    }
    return std::isfinite(dx) && std::isfinite(dy);
}

}  // namespace

FlowField lucas_kanade_dense(const GreyImage& first, const GreyImage& second,
                             const LucasKanadeOptions& o) {
    DS_CHECK(first.width == second.width && first.height == second.height && first.width > 0 &&
                 first.height > 0,
             "images {}x{} and {}x{}", first.width, first.height, second.width, second.height);
    DS_CHECK(o.window_radius >= 1 && o.levels >= 0 && o.iterations >= 1, "options");
    const std::vector<GreyImage> a = pyramid(first, o.levels);
    const std::vector<GreyImage> b = pyramid(second, o.levels);
    const int top = static_cast<int>(a.size()) - 1;
    FlowField out;
    out.width = first.width;
    out.height = first.height;
    const std::size_t n = static_cast<std::size_t>(first.width) * first.height;
    constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
    out.u.assign(n, kNaN);
    out.v.assign(n, kNaN);
    sim::parallel_for(0, first.height, [&](int y) {
        for (int x = 0; x < first.width; ++x) {
            double gx = 0.0, gy = 0.0;
            bool ok = true;
            for (int level = top; level >= 0 && ok; --level) {
                const double scale = std::ldexp(1.0, -level);
                double dx = 0.0, dy = 0.0;
                ok = track_level(a[static_cast<std::size_t>(level)],
                                 b[static_cast<std::size_t>(level)], x * scale, y * scale, gx, gy,
                                 o, dx, dy);
                if (!ok && level > 0) {
                    ok = true;  // too weak at a coarse level: carry the guess down
                    dx = dy = 0.0;
                }
                gx += dx;
                gy += dy;
                if (level > 0) {
                    gx *= 2.0;
                    gy *= 2.0;
                }
            }
            if (!ok) continue;
            const std::size_t i = static_cast<std::size_t>(y) * first.width + x;
            out.u[i] = static_cast<float>(gx);
            out.v[i] = static_cast<float>(gy);
        }
    });
    return out;
}

}  // namespace depthsim::estimators::flow
