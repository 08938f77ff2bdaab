// The stereo pipeline (see stereo_matcher.h).
//
// | option          | methods | default                 | range / meaning                      |
// |-----------------|---------|-------------------------|--------------------------------------|
// | max_disparity   | all     | 64                      | 1 .. image width                     |
// | cost            | all     | bm sad, asw bt, sgm census | see the method table              |
// | window          | bm, asw | bm 9, asw 21            | odd, 1 .. 101 px                     |
// | census W x H    | census  | 9 x 7                   | odd, W H - 1 <= 64                   |
// | truncation      | ad, bt  | 40 grey levels          | > 0                                  |
// | P1, P2          | sgm     | census 8, 96 (5 paths: 16, 160); ad/bt 4, 48 | 0 <= P1 <= P2, C_max + P2 <= 8191 |
// | p2_gradient     | sgm     | 10 grey levels          | >= 0 (0: constant P2)                |
// | paths           | sgm     | 8                       | 8 (two sweeps) or 5 (one pass)       |
// | subpixel        | all     | equiangular (ncc: parabola) | none, parabola, equiangular      |
// | refine_window   | all     | sgm 13, else 0          | 0 (fit on aggregated costs) or odd   |
// | refine_cost     | all     | zsad                    | sad, ssd, zsad, zncc (on the images) |
// | uniqueness      | all     | 0 (off)                 | [0, 1)                               |
// | lr_mode         | all     | forward (fill: diagonal)| forward, diagonal                    |
// | lr_tolerance    | all     | 1 px                    | >= 0                                 |

#include "estimators/stereo/stereo_matcher.h"

#include "estimators/stereo/adaptive_support.h"
#include "estimators/stereo/aggregation.h"
#include "estimators/stereo/census.h"
#include "estimators/stereo/left_right_check.h"
#include "estimators/stereo/matching_cost.h"
#include "estimators/stereo/sgm.h"
#include "estimators/stereo/sgm_single_pass.h"
#include "estimators/stereo/sgm_sweeps.h"
#include "sim/error.h"
#include "sim/parallel.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <utility>

namespace depthsim::estimators::stereo {

namespace {

bool allowed(StereoMethod method, MatchingCost cost) {
    switch (method) {
        case StereoMethod::kBm:
            return cost == MatchingCost::kSad || cost == MatchingCost::kNcc ||
                   cost == MatchingCost::kCensus;
        case StereoMethod::kAsw:
            return cost == MatchingCost::kAd || cost == MatchingCost::kBt;
        case StereoMethod::kSgm:
            return cost == MatchingCost::kCensus || cost == MatchingCost::kAd ||
                   cost == MatchingCost::kBt;
    }
    return false;
}

MatchingCost default_cost(StereoMethod method) {
    switch (method) {
        case StereoMethod::kBm:
            return MatchingCost::kSad;
        case StereoMethod::kAsw:
            return MatchingCost::kBt;
        case StereoMethod::kSgm:
            return MatchingCost::kCensus;
    }
    return MatchingCost::kCensus;
}

// The raw per-pixel cost for bm and asw (float).
CostVolume pixel_cost(const GreyImage& left, const GreyImage& right, const StereoOptions& o) {
    const int nd = o.max_disparity;
    switch (*o.cost) {
        case MatchingCost::kAd:
        case MatchingCost::kSad:
            return absolute_difference(left, right, nd, o.truncation);
        case MatchingCost::kBt:
            return birchfield_tomasi(left, right, nd, o.truncation);
        case MatchingCost::kCensus:
            return to_float(census_cost(left, right, nd, o.census_width, o.census_height, *o.simd));
        case MatchingCost::kNcc:
            return ncc_cost(left, right, nd, *o.window);
    }
    return {};
}

CostVolume bm_volume(const GreyImage& left, const GreyImage& right, const StereoOptions& o) {
    CostVolume raw = pixel_cost(left, right, o);
    if (*o.cost == MatchingCost::kNcc) return raw;  // the window is in the cost
    if (o.aggregation == Aggregation::kGaussian) {
        return gaussian_aggregate(raw, *o.window, o.gaussian_sigma_px);
    }
    return box_aggregate(raw, *o.window);
}

// The selection's by-products the left-right check needs: for the forward check, each left
// pixel's integer winner (-1: none) and its aggregated cost; for the diagonal check, the
// right view's own disparities.
struct LrInputs {
    std::vector<int> winner;
    std::vector<double> winner_cost;
    std::vector<float> right_view;
};

bool forward_check(const StereoOptions& o) { return o.lr_check && *o.lr_mode == LrMode::kForward; }
bool diagonal_check(const StereoOptions& o) {
    return o.lr_check && *o.lr_mode == LrMode::kDiagonal;
}

}  // namespace

// Everything the pipeline allocates per frame but the result.
struct StereoBuffers {
    std::vector<std::uint64_t> codes_l, codes_r;  // census codes
    std::vector<float> padded_l, padded_r;        // census scratch
    LrInputs lr;
    std::vector<int> right_forward;
    std::vector<int> rejected;  // per row, by the left-right check
    RefinementScratch refinement;
    RefinementPlan plan;
    SgmScratch sgm;
};

namespace {

// The result sized for a w x h map (its vectors keep their memory from the last frame).
void size_result(StereoResult& r, int w, int h) {
    const std::size_t n = static_cast<std::size_t>(w) * h;
    r.width = w;
    r.height = h;
    r.disparity.resize(n);
    r.confidence.resize(n);
    r.valid.resize(n);
    r.lr_rejected = 0;
    r.filled = 0;
}

void size_lr(LrInputs& lr, int w, int h, const StereoOptions& o) {
    const std::size_t n = static_cast<std::size_t>(w) * h;
    if (forward_check(o)) {
        lr.winner.resize(n);
        lr.winner_cost.resize(n);
    }
    if (diagonal_check(o)) lr.right_view.resize(n);
}

bool refine_on_images_enabled(const StereoOptions& o) {
    return *o.subpixel != Subpixel::kNone && *o.refine_window > 0;
}

// What finish_row needs prepared for a frame: the refinement's images, the per-row counts.
void prepare_finish(StereoBuffers& b, const GreyImage& left, const GreyImage& right,
                    const StereoOptions& o) {
    if (refine_on_images_enabled(o)) {
        b.plan.prepare(left, right, *o.refine_window, *o.refine_cost, *o.subpixel, b.refinement,
                       *o.simd);
    }
    b.rejected.assign(static_cast<std::size_t>(left.height), 0);
    if (forward_check(o)) b.right_forward.resize(left.pixels.size());
}

// Row y once it is selected: the sub-pixel refinement on the images (when refine_window > 0;
// otherwise the selection has fitted on the costs), the left-right check, the valid mask.
// Rows are independent (the forward check's right view of row y comes from row y's
// winners), so each runs as soon as its selection is done, on the selecting thread.
void finish_row(int y, StereoResult& result, StereoBuffers& b, const StereoOptions& o) {
    const int w = result.width;
    const std::size_t i0 = static_cast<std::size_t>(y) * w;
    float* d = result.disparity.data() + i0;
    if (forward_check(o)) {
        thread_local std::vector<double> best;
        best.resize(static_cast<std::size_t>(w));
        forward_right_view_row(b.lr.winner.data() + i0, b.lr.winner_cost.data() + i0, w,
                               b.right_forward.data() + i0, best.data());
    }
    if (refine_on_images_enabled(o)) b.plan.refine_row(y, d);
    if (forward_check(o)) {
        b.rejected[y] =
            forward_left_right_check_row(d, b.right_forward.data() + i0, w, o.lr_tolerance_px);
    } else if (diagonal_check(o)) {
        b.rejected[y] = left_right_check_row(d, b.lr.right_view.data() + i0, w, o.lr_tolerance_px);
    }
    std::uint8_t* valid = result.valid.data() + i0;
    float* confidence = result.confidence.data() + i0;
    for (int x = 0; x < w; ++x) {
        valid[x] = std::isfinite(d[x]) ? 1 : 0;
        if (!valid[x]) confidence[x] = 0.0f;
    }
}

// After every row: the check's count, and filling (which needs the whole map).
void finish_map(StereoResult& result, StereoBuffers& b, const GreyImage& left,
                const StereoOptions& o) {
    result.lr_rejected = std::accumulate(b.rejected.begin(), b.rejected.end(), 0);
    if (o.fill) {
        result.filled = static_cast<int>(std::count(result.valid.begin(), result.valid.end(), 0));
        fill_occlusions(result.disparity, left, o.fill_options);
    }
}

// Row y of the selection from its costs (pixel x's D costs at row + x * stride): winners
// with their confidence, the fit on the costs when the refinement is not on the images, and
// the by-products for the check. Writes row y of result and lr.
template <typename T>
void select_rows(const T* row, std::size_t stride, int y, const StereoOptions& o,
                 StereoResult& result, LrInputs& lr) {
    const int w = result.width, nd = o.max_disparity;
    const std::size_t i0 = static_cast<std::size_t>(y) * w;
    const bool fit = *o.subpixel != Subpixel::kNone && *o.refine_window == 0;
    const WinnerRow winners = forward_check(o)
                                  ? WinnerRow{lr.winner.data() + i0, lr.winner_cost.data() + i0}
                                  : WinnerRow{};
    select_row(row, stride, w, nd,
               SelectionOptions{fit ? *o.subpixel : Subpixel::kNone, o.uniqueness}, *o.simd,
               result.disparity.data() + i0, result.confidence.data() + i0, winners);
    if (diagonal_check(o))
        right_view_row(row, stride, w, nd, *o.subpixel, lr.right_view.data() + i0);
}

template <typename T>
void finish(const Volume<T>& volume, const GreyImage& left, const GreyImage& right,
            const StereoOptions& o, StereoBuffers& b, StereoResult& result) {
    size_result(result, volume.width, volume.height);
    size_lr(b.lr, volume.width, volume.height, o);
    prepare_finish(b, left, right, o);
    const std::size_t stride = static_cast<std::size_t>(volume.disparities);
    sim::parallel_for(tbb::blocked_range<int>(0, volume.height, 8),
                      [&](const tbb::blocked_range<int>& rows) {
                          for (int y = rows.begin(); y != rows.end(); ++y) {
                              select_rows(volume.at(0, y), stride, y, o, result, b.lr);
                              finish_row(y, result, b, o);
                          }
                      });
    finish_map(result, b, left, o);
}

// SGM with line buffers (sgm_sweeps.h): census costs computed per row from the census codes
// (AD/BT costs from their quantised volume), the disparity selection done on each S row as
// soon as it is complete; no cost or S volume beyond sgm_rows' own.
void match_sgm(const GreyImage& left, const GreyImage& right, const StereoOptions& o,
               StereoBuffers& b, StereoResult& result) {
    const int w = left.width, h = left.height, nd = o.max_disparity;
    const bool census = *o.cost == MatchingCost::kCensus;
    CostVolume16 volume;
    int max_cost = 0;
    if (census) {
        sim::parallel_invoke(
            [&] {
                census_transform(left, o.census_width, o.census_height, b.codes_l, b.padded_l,
                                 *o.simd);
            },
            [&] {
                census_transform(right, o.census_width, o.census_height, b.codes_r, b.padded_r,
                                 *o.simd);
            },
            [&] { prepare_finish(b, left, right, o); });
        max_cost = o.census_width * o.census_height - 1;
    } else {
        const auto truncation = static_cast<std::uint16_t>(std::ceil(o.truncation));
        volume = quantise(pixel_cost(left, right, o), 1.0f, truncation);
        max_cost = truncation;
        prepare_finish(b, left, right, o);
    }
    const CostRowFn costs = [&](int y, std::uint16_t* row, std::size_t stride) {
        const std::size_t i = static_cast<std::size_t>(y) * w;
        if (census) {
            census_cost_row(b.codes_l.data() + i, b.codes_r.data() + i, w, nd, row, stride,
                            *o.simd);
        } else {
            for (int x = 0; x < w; ++x) std::copy_n(volume.at(x, y), nd, row + x * stride);
        }
    };
    size_result(result, w, h);
    size_lr(b.lr, w, h, o);
    const SumRowFn select = [&](int y, const std::uint16_t* row, std::size_t stride) {
        select_rows(row, stride, y, o, result, b.lr);
        finish_row(y, result, b, o);
    };
    const SgmParams params{*o.p1, *o.p2, o.p2_gradient};
    if (*o.paths == 5) {
        sgm_rows_single_pass({w, h, nd, max_cost}, costs, left, params, select, &b.sgm, *o.simd);
    } else {
        sgm_rows({w, h, nd, max_cost}, costs, left, params, select, &b.sgm, *o.simd);
    }
    finish_map(result, b, left, o);
}

void run_pipeline(const GreyImage& left, const GreyImage& right, const StereoOptions& o,
                  StereoBuffers& b, StereoResult& result) {
    DS_CHECK(left.width == right.width && left.height == right.height, "{}x{} vs {}x{}", left.width,
             left.height, right.width, right.height);
    DS_CHECK(o.cost && o.window && o.p1 && o.p2 && o.asw_gamma_p && o.subpixel && o.refine_window &&
                 o.refine_cost && o.lr_mode && o.simd &&
                 (o.method != StereoMethod::kSgm || o.paths),
             "options not resolved");
    switch (o.method) {
        case StereoMethod::kBm:
            return finish(bm_volume(left, right, o), left, right, o, b, result);
        case StereoMethod::kAsw: {
            const CostVolume raw = pixel_cost(left, right, o);
            return finish(asw_aggregate(raw, left, right,
                                        AswParams{*o.window, o.asw_gamma_c, *o.asw_gamma_p}),
                          left, right, o, b, result);
        }
        case StereoMethod::kSgm:
            return match_sgm(left, right, o, b, result);
    }
}

// The method's cost, window and paths (defaults, then the combinations that are possible).
void resolve_method(StereoOptions& o) {
    if (!o.cost) o.cost = default_cost(o.method);
    if (!allowed(o.method, *o.cost)) {
        throw sim::UsageError(fmt::format("--cost {}: not a cost of method {} ({})",
                                          to_string(*o.cost), to_string(o.method),
                                          o.method == StereoMethod::kBm    ? "sad, ncc, census"
                                          : o.method == StereoMethod::kAsw ? "ad, bt"
                                                                           : "census, ad, bt"));
    }
    if (o.method == StereoMethod::kSgm && o.window) {
        throw sim::UsageError("--window: does not apply to method sgm (its cost is per pixel)");
    }
    if (o.method != StereoMethod::kSgm && o.paths) {
        throw sim::UsageError(
            fmt::format("--paths: applies to method sgm only, not {}", to_string(o.method)));
    }
    if (o.method == StereoMethod::kSgm && !o.paths) o.paths = 8;
    if (o.paths && *o.paths != 8 && *o.paths != 5) {
        throw sim::UsageError(fmt::format("--paths: must be 8 or 5, got {}", *o.paths));
    }
    if (!o.window) o.window = o.method == StereoMethod::kAsw ? 21 : 9;
    if (*o.window < 1 || *o.window > 101 || *o.window % 2 == 0) {
        throw sim::UsageError(fmt::format("--window: must be odd in [1, 101], got {}", *o.window));
    }
}

// The census window, the SGM penalties and the AD/BT truncation.
void resolve_costs(StereoOptions& o) {
    if (o.census_width % 2 == 0 || o.census_height % 2 == 0 || o.census_width < 1 ||
        o.census_height < 1 || o.census_width * o.census_height - 1 > kMaxCensusBits ||
        o.census_width * o.census_height < 2) {
        throw sim::UsageError(fmt::format(
            "--census-window: must be WxH, both odd, with 1 <= W H - 1 <= 64, got {}x{}",
            o.census_width, o.census_height));
    }
    const bool census = *o.cost == MatchingCost::kCensus;
    // The 5-path pass sums fewer paths, and on the rendered scenes of the stereo tests it
    // wants about twice the census penalties (bad-1.0 with the default refinement on the
    // sphere 3.68% at 16 / 160 against 4.32% at 8 / 96; boxes 2.72% against 3.28%).
    const bool five = o.paths && *o.paths == 5;
    if (!o.p1) o.p1 = census ? (five ? 16 : 8) : 4;
    if (!o.p2) o.p2 = std::max(*o.p1, census ? (five ? 160 : 96) : 48);
    const int max_cost =
        census ? o.census_width * o.census_height - 1 : static_cast<int>(std::ceil(o.truncation));
    if (*o.p1 < 0 || *o.p2 < *o.p1 || max_cost + *o.p2 > kMaxSgmCostPlusP2) {
        throw sim::UsageError(fmt::format(
            "--p1/--p2: must satisfy 0 <= P1 <= P2 <= {} (largest cost {}), got P1 {} P2 {}",
            kMaxSgmCostPlusP2 - max_cost, max_cost, *o.p1, *o.p2));
    }
    if (!(o.truncation > 0.0f) || o.truncation > 4096.0f) {
        throw sim::UsageError(
            fmt::format("--truncation: must be in (0, 4096] grey levels, got {}", o.truncation));
    }
}

// The sub-pixel step and the left-right check's mode.
void resolve_refinement(StereoOptions& o) {
    if (!o.refine_window) o.refine_window = o.method == StereoMethod::kSgm ? kSgmRefineWindow : 0;
    if (!o.lr_mode) o.lr_mode = o.fill ? LrMode::kDiagonal : LrMode::kForward;
    if (*o.refine_window < 0 || *o.refine_window > 101 ||
        (*o.refine_window > 0 && *o.refine_window % 2 == 0)) {
        throw sim::UsageError(
            fmt::format("--refine-window: must be 0 or odd in [1, 101], got {}", *o.refine_window));
    }
    if (!o.refine_cost) o.refine_cost = kDefaultRefineCost;
    if (!o.subpixel) {
        const bool l2 = *o.refine_window > 0 ? *o.refine_cost == RefinementCost::kZncc ||
                                                   *o.refine_cost == RefinementCost::kSsd
                                             : *o.cost == MatchingCost::kNcc;
        o.subpixel = l2 ? Subpixel::kParabola : Subpixel::kEquiangular;
    }
}

// The remaining defaults and ranges, and the SIMD level.
void resolve_rest(StereoOptions& o) {
    if (o.gaussian_sigma_px <= 0.0) o.gaussian_sigma_px = *o.window / 4.0;
    if (!o.asw_gamma_p) o.asw_gamma_p = *o.window / 2.0;
    if (!(o.uniqueness >= 0.0 && o.uniqueness < 1.0)) {
        throw sim::UsageError(fmt::format("--uniqueness: must be in [0, 1), got {}", o.uniqueness));
    }
    if (!(o.lr_tolerance_px >= 0.0)) {
        throw sim::UsageError(
            fmt::format("--lr-tolerance: must be >= 0 px, got {}", o.lr_tolerance_px));
    }
    if (!(o.p2_gradient >= 0.0)) {
        throw sim::UsageError(
            fmt::format("--p2-gradient: must be >= 0 grey levels, got {}", o.p2_gradient));
    }
    if (o.simd) {
        sim::require_simd_level(*o.simd);
    } else {
        o.simd = sim::simd_level();
    }
}

}  // namespace

// The steps in this order: each error names the first option found wrong.
StereoOptions resolve(const StereoOptions& options) {
    StereoOptions o = options;
    resolve_method(o);
    resolve_costs(o);
    resolve_refinement(o);
    resolve_rest(o);
    return o;
}

StereoResult match_stereo(const GreyImage& left, const GreyImage& right, const StereoOptions& o) {
    StereoBuffers buffers;
    StereoResult result;
    run_pipeline(left, right, o, buffers, result);
    return result;
}

StereoMatcher::StereoMatcher(StereoOptions options)
    : m_options(std::move(options)), m_buffers(std::make_unique<StereoBuffers>()) {}

StereoMatcher::~StereoMatcher() = default;

const StereoResult& StereoMatcher::match(const GreyImage& left, const GreyImage& right) {
    run_pipeline(left, right, m_options, *m_buffers, m_result);
    return m_result;
}

std::string to_string(StereoMethod method) {
    switch (method) {
        case StereoMethod::kBm:
            return "bm";
        case StereoMethod::kAsw:
            return "asw";
        case StereoMethod::kSgm:
            return "sgm";
    }
    return "?";
}

std::string to_string(MatchingCost cost) {
    switch (cost) {
        case MatchingCost::kAd:
            return "ad";
        case MatchingCost::kBt:
            return "bt";
        case MatchingCost::kSad:
            return "sad";
        case MatchingCost::kNcc:
            return "ncc";
        case MatchingCost::kCensus:
            return "census";
    }
    return "?";
}

std::string to_string(LrMode mode) { return mode == LrMode::kForward ? "forward" : "diagonal"; }

std::string to_string(Subpixel subpixel) {
    switch (subpixel) {
        case Subpixel::kNone:
            return "none";
        case Subpixel::kParabola:
            return "parabola";
        case Subpixel::kEquiangular:
            return "equiangular";
    }
    return "?";
}

nlohmann::json to_json(const StereoOptions& o) {
    nlohmann::json j = {{"method", to_string(o.method)},
                        {"max_disp", o.max_disparity},
                        {"cost", o.cost ? to_string(*o.cost) : "default"},
                        {"subpixel", o.subpixel ? to_string(*o.subpixel) : "default"},
                        {"refine_window_px", o.refine_window.value_or(0)},
                        {"refine_cost", o.refine_cost ? to_string(*o.refine_cost) : "default"},
                        {"lr_mode", o.lr_mode ? to_string(*o.lr_mode) : "default"},
                        {"uniqueness", o.uniqueness},
                        {"lr_check", o.lr_check},
                        {"lr_tolerance_px", o.lr_tolerance_px},
                        {"fill", o.fill}};
    const bool census = o.cost && *o.cost == MatchingCost::kCensus;
    if (census)
        j["census_window"] = {o.census_width, o.census_height};
    else
        j["truncation_grey"] = o.truncation;
    if (o.method != StereoMethod::kSgm && o.window) j["window_px"] = *o.window;
    if (o.method == StereoMethod::kBm && o.cost && *o.cost != MatchingCost::kNcc) {
        j["aggregation"] = o.aggregation == Aggregation::kBox ? "box" : "gaussian";
        if (o.aggregation == Aggregation::kGaussian) j["gaussian_sigma_px"] = o.gaussian_sigma_px;
    }
    if (o.method == StereoMethod::kSgm) {
        j["p1"] = o.p1.value_or(0);
        j["p2"] = o.p2.value_or(0);
        j["p2_gradient_grey"] = o.p2_gradient;
        j["paths"] = o.paths.value_or(8);
    }
    if (o.method == StereoMethod::kAsw) {
        j["gamma_c_grey"] = o.asw_gamma_c;
        j["gamma_p_px"] = o.asw_gamma_p.value_or(0.0);
    }
    if (o.fill) {
        j["fill_median_radius_px"] = o.fill_options.median_radius_px;
        j["fill_sigma_grey"] = o.fill_options.sigma_grey;
        j["fill_sigma_px"] = o.fill_options.sigma_px;
    }
    return j;
}

}  // namespace depthsim::estimators::stereo
