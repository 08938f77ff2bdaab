#include "sim/specular_albedo.h"

#include "sim/bsdf.h"
#include "sim/math.h"
#include "sim/parallel.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace depthsim::sim {

namespace {

constexpr int kMu = 48;       // table rows: sqrt(mu) at (i + 0.5) / kMu, dense at grazing
constexpr int kAlpha = 64;    // table columns: sqrt(alpha) at j / (kAlpha - 1)
constexpr int kStrata = 24;   // kStrata^2 stratified samples per entry
constexpr double kF0 = 0.04;  // glTF dielectric (IOR 1.5)

double root_mu_of(int i) { return (i + 0.5) / kMu; }
double mu_of(int i) { return root_mu_of(i) * root_mu_of(i); }
// Columns are uniform in sqrt(alpha) = perceptual roughness, where E changes fastest.
double alpha_of(int j) {
    const double r = static_cast<double>(j) / (kAlpha - 1);
    return std::max(r * r, kGgxMinAlpha);
}

// E by stratified visible-normal sampling: for h ~ D_wo and wi the reflection of
// wo, f cos / pdf = F(wo.h) G2 / G1(wo), bounded in [0, 1], so 1024 strata give
// ~5e-4 accuracy (deterministic: the strata centres, no random numbers).
double integrate(double mu, double alpha) {
    const Vec3d wo(std::sqrt(std::max(0.0, 1.0 - mu * mu)), 0.0, mu);
    const double a2 = alpha * alpha;
    const auto lambda = [&](double c) {
        const double c2 = c * c;
        return 0.5 * (std::sqrt(1.0 + a2 * (1.0 - c2) / c2) - 1.0);
    };
    const double lambda_o = lambda(mu);
    double sum = 0.0;
    for (int a = 0; a < kStrata; ++a) {
        for (int b = 0; b < kStrata; ++b) {
            const Vec3d h =
                ggx_sample_visible_normal(wo, alpha, (a + 0.5) / kStrata, (b + 0.5) / kStrata);
            const double o_dot_h = wo.dot(h);
            const Vec3d wi = 2.0 * o_dot_h * h - wo;
            if (wi.z() <= 0.0) continue;
            const double x = 1.0 - std::max(o_dot_h, 0.0);
            const double fresnel = kF0 + (1.0 - kF0) * x * x * x * x * x;
            sum += fresnel * (1.0 + lambda_o) / (1.0 + lambda_o + lambda(wi.z()));
        }
    }
    return sum / (kStrata * kStrata);
}

struct Tables {
    std::array<std::array<double, kAlpha>, kMu> albedo{};
    std::array<double, kAlpha> average{};
    Tables() {
        // Entries are independent: filled in parallel, each a pure function of (i, j). The
        // first use is inside a render's tile loop, so the fill is isolated: a thread that
        // waits for it must not take another tile, which could reach this initialisation
        // again on the same thread and wait for itself.
        tbb::this_task_arena::isolate([&] {
            sim::parallel_for(0, kMu, [&](int i) {
                for (int j = 0; j < kAlpha; ++j) albedo[i][j] = integrate(mu_of(i), alpha_of(j));
            });
        });
        // E_avg = 2 integral E mu dmu = 4 integral E t^3 dt with t = sqrt(mu): the
        // midpoint rule on the table's rows.
        for (int j = 0; j < kAlpha; ++j) {
            double s = 0.0;
            for (int i = 0; i < kMu; ++i) s += albedo[i][j] * std::pow(root_mu_of(i), 3.0);
            average[j] = 4.0 * s / kMu;
        }
    }
};

// Computed once on first use (thread-safe initialisation of a function-local
// constant); a pure function of nothing, so every run gets the same numbers.
const Tables& tables() {
    static const Tables t;
    return t;
}

// Position of alpha between columns.
void column(double alpha, int& j, double& w) {
    const double x = std::clamp(std::sqrt(alpha), 0.0, 1.0) * (kAlpha - 1);
    j = std::min(static_cast<int>(x), kAlpha - 2);
    w = x - j;
}

}  // namespace

double dielectric_specular_albedo(double mu, double alpha) {
    const Tables& t = tables();
    int j;
    double wa;
    column(alpha, j, wa);
    const double y = std::clamp(std::sqrt(std::max(mu, 0.0)) * kMu - 0.5, 0.0, kMu - 1.0);
    const int i = std::min(static_cast<int>(y), kMu - 2);
    const double wm = y - i;
    const auto row = [&](int r) { return (1.0 - wa) * t.albedo[r][j] + wa * t.albedo[r][j + 1]; };
    return (1.0 - wm) * row(i) + wm * row(i + 1);
}

double dielectric_specular_albedo_average(double alpha) {
    const Tables& t = tables();
    int j;
    double w;
    column(alpha, j, w);
    return (1.0 - w) * t.average[j] + w * t.average[j + 1];
}

}  // namespace depthsim::sim
