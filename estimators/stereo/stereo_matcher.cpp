// The stereo pipeline (see stereo_matcher.h).
//
// | option          | methods | default                 | range / meaning                      |
// |-----------------|---------|-------------------------|--------------------------------------|
// | max_disparity   | all     | 64                      | 1 .. image width                     |
// | cost            | all     | bm sad, asw bt, sgm census | see the method table              |
// | window          | bm, asw | bm 9, asw 21            | odd, 1 .. 101 px                     |
// | census W x H    | census  | 9 x 7                   | odd, W H - 1 <= 64                   |
// | truncation      | ad, bt  | 40 grey levels          | > 0                                  |
// | P1, P2          | sgm     | census 8, 96; ad/bt 4, 48 | 0 <= P1 <= P2, C_max + P2 <= 8191  |
// | p2_gradient     | sgm     | 10 grey levels          | >= 0 (0: constant P2)                |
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
#include "sim/error.h"

#include <fmt/format.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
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
        case StereoMethod::kBm: return MatchingCost::kSad;
        case StereoMethod::kAsw: return MatchingCost::kBt;
        case StereoMethod::kSgm: return MatchingCost::kCensus;
    }
    return MatchingCost::kCensus;
}

// The raw per-pixel cost for bm and asw (float).
CostVolume pixel_cost(const GreyImage& left, const GreyImage& right, const StereoOptions& o) {
    const int nd = o.max_disparity;
    switch (*o.cost) {
        case MatchingCost::kAd:
        case MatchingCost::kSad: return absolute_difference(left, right, nd, o.truncation);
        case MatchingCost::kBt: return birchfield_tomasi(left, right, nd, o.truncation);
        case MatchingCost::kCensus:
            return to_float(census_cost(left, right, nd, o.census_width, o.census_height));
        case MatchingCost::kNcc: return ncc_cost(left, right, nd, *o.window);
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

CostVolume16 sgm_volume(const GreyImage& left, const GreyImage& right, const StereoOptions& o) {
    CostVolume16 cost =
        *o.cost == MatchingCost::kCensus
            ? census_cost(left, right, o.max_disparity, o.census_width, o.census_height)
            : quantise(pixel_cost(left, right, o), 1.0f, static_cast<std::uint16_t>(
                                                             std::ceil(o.truncation)));
    return sgm_aggregate(cost, left, SgmParams{*o.p1, *o.p2, o.p2_gradient});
}

// The sub-pixel fit on the volume's own costs, as select_disparity does it: integer winners
// d with 0 < d < min(D, x + 1) - 1 move by the fit through their neighbours' costs.
template <typename T>
void refine_on_volume(std::vector<float>& disparity, const Volume<T>& volume, Subpixel fit) {
    const int w = volume.width;
    tbb::parallel_for(tbb::blocked_range<int>(0, volume.height, 8),
                      [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            for (int x = 0; x < w; ++x) {
                float& d = disparity[static_cast<std::size_t>(y) * w + x];
                if (!std::isfinite(d)) continue;
                const int best = static_cast<int>(d), n = std::min(volume.disparities, x + 1);
                if (best <= 0 || best >= n - 1) continue;
                const T* c = volume.at(x, y);
                d = static_cast<float>(best +
                                       subpixel_offset(c[best - 1], c[best], c[best + 1], fit));
            }
        }
    });
}

// The integer winners (-1: none) and their aggregated costs, for the forward check.
template <typename T>
std::pair<std::vector<int>, std::vector<double>> winners(const std::vector<float>& disparity,
                                                        const Volume<T>& volume) {
    std::vector<int> winner(disparity.size(), -1);
    std::vector<double> cost(disparity.size(), 0.0);
    for (int y = 0; y < volume.height; ++y) {
        for (int x = 0; x < volume.width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * volume.width + x;
            if (!std::isfinite(disparity[i])) continue;
            winner[i] = static_cast<int>(disparity[i]);
            cost[i] = static_cast<double>(volume.at(x, y)[winner[i]]);
        }
    }
    return {std::move(winner), std::move(cost)};
}

template <typename T>
StereoResult finish(const Volume<T>& volume, const GreyImage& left, const GreyImage& right,
                    const StereoOptions& o) {
    // Integer winners first: the forward check maps them, and the fit refines them.
    DisparityMap map = select_disparity(volume, SelectionOptions{Subpixel::kNone, o.uniqueness});
    std::vector<int> right_forward;
    if (o.lr_check && *o.lr_mode == LrMode::kForward) {
        const auto [winner, cost] = winners(map.disparity, volume);
        right_forward = forward_right_view(winner, cost, map.width, map.height);
    }
    if (*o.subpixel != Subpixel::kNone) {
        if (*o.refine_window > 0) {
            refine_on_images(map.disparity, left, right, *o.refine_window, *o.refine_cost,
                             *o.subpixel);
        } else {
            refine_on_volume(map.disparity, volume, *o.subpixel);
        }
    }
    StereoResult result{map.width, map.height, std::move(map.disparity),
                        std::move(map.confidence), {}, 0, 0};
    if (o.lr_check && *o.lr_mode == LrMode::kForward) {
        result.lr_rejected = forward_left_right_check(result.disparity, right_forward, result.width,
                                                      result.height, o.lr_tolerance_px);
    } else if (o.lr_check) {
        result.lr_rejected =
            left_right_check(result.disparity, right_view_disparity(volume, *o.subpixel),
                             result.width, result.height, o.lr_tolerance_px);
    }
    result.valid.resize(result.disparity.size());
    for (std::size_t i = 0; i < result.disparity.size(); ++i) {
        result.valid[i] = std::isfinite(result.disparity[i]) ? 1 : 0;
        if (!result.valid[i]) result.confidence[i] = 0.0f;
    }
    if (o.fill) {
        result.filled = static_cast<int>(std::count(result.valid.begin(), result.valid.end(), 0));
        fill_occlusions(result.disparity, left, o.fill_options);
    }
    return result;
}

}  // namespace

StereoOptions resolve(const StereoOptions& options) {
    StereoOptions o = options;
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
    if (!o.window) o.window = o.method == StereoMethod::kAsw ? 21 : 9;
    if (*o.window < 1 || *o.window > 101 || *o.window % 2 == 0) {
        throw sim::UsageError(fmt::format("--window: must be odd in [1, 101], got {}", *o.window));
    }
    if (o.census_width % 2 == 0 || o.census_height % 2 == 0 || o.census_width < 1 ||
        o.census_height < 1 || o.census_width * o.census_height - 1 > kMaxCensusBits ||
        o.census_width * o.census_height < 2) {
        throw sim::UsageError(fmt::format(
            "--census-window: must be WxH, both odd, with 1 <= W H - 1 <= 64, got {}x{}",
            o.census_width, o.census_height));
    }
    const bool census = *o.cost == MatchingCost::kCensus;
    if (!o.p1) o.p1 = census ? 8 : 4;
    if (!o.p2) o.p2 = std::max(*o.p1, census ? 96 : 48);
    const int max_cost = census ? o.census_width * o.census_height - 1
                                : static_cast<int>(std::ceil(o.truncation));
    if (*o.p1 < 0 || *o.p2 < *o.p1 || max_cost + *o.p2 > kMaxSgmCostPlusP2) {
        throw sim::UsageError(fmt::format(
            "--p1/--p2: must satisfy 0 <= P1 <= P2 <= {} (largest cost {}), got P1 {} P2 {}",
            kMaxSgmCostPlusP2 - max_cost, max_cost, *o.p1, *o.p2));
    }
    if (!(o.truncation > 0.0f) || o.truncation > 4096.0f) {
        throw sim::UsageError(fmt::format("--truncation: must be in (0, 4096] grey levels, got {}",
                                          o.truncation));
    }
    if (!o.refine_window) o.refine_window = o.method == StereoMethod::kSgm ? kSgmRefineWindow : 0;
    if (!o.lr_mode) o.lr_mode = o.fill ? LrMode::kDiagonal : LrMode::kForward;
    if (*o.refine_window < 0 || *o.refine_window > 101 ||
        (*o.refine_window > 0 && *o.refine_window % 2 == 0)) {
        throw sim::UsageError(fmt::format("--refine-window: must be 0 or odd in [1, 101], got {}",
                                          *o.refine_window));
    }
    if (!o.refine_cost) o.refine_cost = kDefaultRefineCost;
    if (!o.subpixel) {
        const bool l2 = *o.refine_window > 0 ? *o.refine_cost == RefinementCost::kZncc ||
                                                   *o.refine_cost == RefinementCost::kSsd
                                             : *o.cost == MatchingCost::kNcc;
        o.subpixel = l2 ? Subpixel::kParabola : Subpixel::kEquiangular;
    }
    if (o.gaussian_sigma_px <= 0.0) o.gaussian_sigma_px = *o.window / 4.0;
    if (!o.asw_gamma_p) o.asw_gamma_p = *o.window / 2.0;
    if (!(o.uniqueness >= 0.0 && o.uniqueness < 1.0)) {
        throw sim::UsageError(fmt::format("--uniqueness: must be in [0, 1), got {}", o.uniqueness));
    }
    if (!(o.lr_tolerance_px >= 0.0)) {
        throw sim::UsageError(fmt::format("--lr-tolerance: must be >= 0 px, got {}", o.lr_tolerance_px));
    }
    if (!(o.p2_gradient >= 0.0)) {
        throw sim::UsageError(fmt::format("--p2-gradient: must be >= 0 grey levels, got {}", o.p2_gradient));
    }
    return o;
}

StereoResult match_stereo(const GreyImage& left, const GreyImage& right,
                          const StereoOptions& o) {
    DS_CHECK(left.width == right.width && left.height == right.height, "{}x{} vs {}x{}",
             left.width, left.height, right.width, right.height);
    DS_CHECK(o.cost && o.window && o.p1 && o.p2 && o.asw_gamma_p && o.subpixel && o.refine_window &&
                 o.refine_cost && o.lr_mode,
             "options not resolved");
    switch (o.method) {
        case StereoMethod::kBm: return finish(bm_volume(left, right, o), left, right, o);
        case StereoMethod::kAsw: {
            const CostVolume raw = pixel_cost(left, right, o);
            return finish(asw_aggregate(raw, left, right,
                                        AswParams{*o.window, o.asw_gamma_c, *o.asw_gamma_p}),
                          left, right, o);
        }
        case StereoMethod::kSgm: return finish(sgm_volume(left, right, o), left, right, o);
    }
    return {};
}

std::string to_string(StereoMethod method) {
    switch (method) {
        case StereoMethod::kBm: return "bm";
        case StereoMethod::kAsw: return "asw";
        case StereoMethod::kSgm: return "sgm";
    }
    return "?";
}

std::string to_string(MatchingCost cost) {
    switch (cost) {
        case MatchingCost::kAd: return "ad";
        case MatchingCost::kBt: return "bt";
        case MatchingCost::kSad: return "sad";
        case MatchingCost::kNcc: return "ncc";
        case MatchingCost::kCensus: return "census";
    }
    return "?";
}

std::string to_string(LrMode mode) {
    return mode == LrMode::kForward ? "forward" : "diagonal";
}

std::string to_string(Subpixel subpixel) {
    switch (subpixel) {
        case Subpixel::kNone: return "none";
        case Subpixel::kParabola: return "parabola";
        case Subpixel::kEquiangular: return "equiangular";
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
    if (census) j["census_window"] = {o.census_width, o.census_height};
    else j["truncation_grey"] = o.truncation;
    if (o.method != StereoMethod::kSgm && o.window) j["window_px"] = *o.window;
    if (o.method == StereoMethod::kBm && o.cost && *o.cost != MatchingCost::kNcc) {
        j["aggregation"] = o.aggregation == Aggregation::kBox ? "box" : "gaussian";
        if (o.aggregation == Aggregation::kGaussian) j["gaussian_sigma_px"] = o.gaussian_sigma_px;
    }
    if (o.method == StereoMethod::kSgm) {
        j["p1"] = o.p1.value_or(0);
        j["p2"] = o.p2.value_or(0);
        j["p2_gradient_grey"] = o.p2_gradient;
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
