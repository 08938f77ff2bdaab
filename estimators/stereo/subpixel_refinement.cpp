// Sub-pixel refinement on window costs of the images (see subpixel_refinement.h).

#include "estimators/stereo/subpixel_refinement.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace depthsim::estimators::stereo {

namespace {

// The window of left pixel (x, y) against right pixel (x - k, y): rows clipped to the image,
// columns clamped so that both stay inside their images.
struct Window {
    int y0, y1, radius;
};

// The window costs at shifts k - 1, k, k + 1 in one pass; `mean_l`, `mean_r[s]` are
// subtracted (0 for SAD and SSD). `Clamp`: columns clamped to the image (near its edges);
// without, every column is inside both images. Sums in a fixed order: deterministic.
template <RefinementCost kCost, bool kClamp>
void window_costs(const GreyImage& left, const GreyImage& right, int x, int k, const Window& win,
                  float mean_l, const float mean_r[3], double out[3]) {
    float sum[3] = {0, 0, 0}, sum_ll = 0, sum_rr[3] = {0, 0, 0};
    const int last = left.width - 1;
    for (int j = win.y0; j <= win.y1; ++j) {
        const float* l_row = left.pixels.data() + static_cast<std::size_t>(j) * left.width;
        const float* r_row = right.pixels.data() + static_cast<std::size_t>(j) * right.width;
        for (int i = -win.radius; i <= win.radius; ++i) {
            const float l = l_row[kClamp ? std::clamp(x + i, 0, last) : x + i] - mean_l;
            for (int s = 0; s < 3; ++s) {
                const int xr = x + i - (k - 1 + s);
                const float r = r_row[kClamp ? std::clamp(xr, 0, last) : xr] - mean_r[s];
                if constexpr (kCost == RefinementCost::kSad || kCost == RefinementCost::kZsad) {
                    sum[s] += std::abs(l - r);
                } else if constexpr (kCost == RefinementCost::kSsd) {
                    sum[s] += (l - r) * (l - r);
                } else {
                    sum[s] += l * r;
                    sum_rr[s] += r * r;
                }
            }
            if constexpr (kCost == RefinementCost::kZncc) sum_ll += l * l;
        }
    }
    for (int s = 0; s < 3; ++s) {
        if constexpr (kCost == RefinementCost::kZncc) {
            const double den = std::sqrt(static_cast<double>(sum_ll) * sum_rr[s]);
            out[s] = den > 0.0 ? 1.0 - sum[s] / den : 1.0;  // 0 (same up to gain, offset) .. 2
        } else {
            out[s] = sum[s];
        }
    }
}

template <RefinementCost kCost>
void costs_at(const GreyImage& left, const GreyImage& right, int x, int k, const Window& win,
              float mean_l, const float mean_r[3], double out[3]) {
    const bool inside = x - win.radius - (k + 1) >= 0 && x + win.radius < left.width;
    if (inside) {
        window_costs<kCost, false>(left, right, x, k, win, mean_l, mean_r, out);
    } else {
        window_costs<kCost, true>(left, right, x, k, win, mean_l, mean_r, out);
    }
}

// The window means of `image` at every pixel of row y (clamped columns, as window_cost).
std::vector<float> row_means(const GreyImage& image, const Window& win) {
    std::vector<double> columns(image.width, 0.0);
    std::vector<float> means(image.width);
    for (int j = win.y0; j <= win.y1; ++j) {
        for (int x = 0; x < image.width; ++x) columns[x] += image.at(x, j);
    }
    const double n = (win.y1 - win.y0 + 1) * (2.0 * win.radius + 1);
    for (int x = 0; x < image.width; ++x) {
        double sum = 0.0;  // summed afresh per pixel: no running sum, no drift
        for (int i = -win.radius; i <= win.radius; ++i) {
            sum += columns[std::clamp(x + i, 0, image.width - 1)];
        }
        means[x] = static_cast<float>(sum / n);
    }
    return means;
}

double refined(const GreyImage& left, const GreyImage& right, int x, int k, const Window& win,
               RefinementCost cost, Subpixel fit, const std::vector<float>& mean_l,
               const std::vector<float>& mean_r) {
    const bool zero_mean = cost == RefinementCost::kZsad || cost == RefinementCost::kZncc;
    const float ml = zero_mean ? mean_l[x] : 0.0f;
    float mr[3] = {0, 0, 0};
    if (zero_mean) {
        for (int s = 0; s < 3; ++s) mr[s] = mean_r[x - (k - 1 + s)];
    }
    double c[3];
    switch (cost) {
        case RefinementCost::kSad:
            costs_at<RefinementCost::kSad>(left, right, x, k, win, ml, mr, c);
            break;
        case RefinementCost::kSsd:
            costs_at<RefinementCost::kSsd>(left, right, x, k, win, ml, mr, c);
            break;
        case RefinementCost::kZsad:
            costs_at<RefinementCost::kZsad>(left, right, x, k, win, ml, mr, c);
            break;
        case RefinementCost::kZncc:
            costs_at<RefinementCost::kZncc>(left, right, x, k, win, ml, mr, c);
            break;
    }
    return k + subpixel_offset(c[0], c[1], c[2], fit);
}

}  // namespace

void refine_on_images(std::vector<float>& disparity, const GreyImage& left, const GreyImage& right,
                      int window, RefinementCost cost, Subpixel fit) {
    const int w = left.width, h = left.height, radius = window / 2;
    const bool zero_mean = cost == RefinementCost::kZsad || cost == RefinementCost::kZncc;
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
        std::vector<float> mean_l, mean_r;
        for (int y = rows.begin(); y != rows.end(); ++y) {
            const Window win{std::max(y - radius, 0), std::min(y + radius, h - 1), radius};
            if (zero_mean) {
                mean_l = row_means(left, win);
                mean_r = row_means(right, win);
            }
            for (int x = 0; x < w; ++x) {
                float& d = disparity[static_cast<std::size_t>(y) * w + x];
                if (!std::isfinite(d)) continue;
                const int k = static_cast<int>(std::lround(d));
                if (k < 1 || x - k - 1 < 0) continue;
                d = static_cast<float>(refined(left, right, x, k, win, cost, fit, mean_l, mean_r));
            }
        }
    });
}

std::string to_string(RefinementCost cost) {
    switch (cost) {
        case RefinementCost::kSad:
            return "sad";
        case RefinementCost::kSsd:
            return "ssd";
        case RefinementCost::kZsad:
            return "zsad";
        case RefinementCost::kZncc:
            return "zncc";
    }
    return "?";
}

}  // namespace depthsim::estimators::stereo
