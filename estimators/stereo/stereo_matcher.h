#pragma once
// The stereo pipeline: matching cost -> aggregation -> winner-takes-all with sub-pixel
// refinement and confidence -> left-right check -> optional occlusion filling.
//
//   method  cost (default)                 aggregation
//   bm      sad | ncc | census (sad)       box (or Gaussian) over `window`
//   asw     ad | bt (bt)                   adaptive support weights over `window`
//   sgm     census | bt | ad (census)      8-path SGM in two sweeps, or 5 paths in one pass
//                                          (costs in integers: census Hamming distances;
//                                          AD/BT rounded grey levels)
//
// Costs are on grey images in grey levels (see cost_volume.h). The left-right check's right
// view is, by default, the left view's integer winners mapped across (as OpenCV's
// StereoSGBM), or the right view's own WTA along the volume's diagonals
// (left_right_check.h). SGM finishes each row (selection, refinement, check) as soon as
// its path sums are complete.

#include "estimators/stereo/cost_volume.h"
#include "estimators/stereo/disparity_selection.h"
#include "estimators/stereo/occlusion_fill.h"
#include "estimators/stereo/subpixel_refinement.h"
#include "sim/simd.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::estimators::stereo {

enum class StereoMethod { kBm, kAsw, kSgm };
enum class MatchingCost { kAd, kBt, kSad, kNcc, kCensus };
enum class Aggregation { kBox, kGaussian };
/// How the left-right check gets the right view's disparity (left_right_check.h).
enum class LrMode { kForward, kDiagonal };

/// The window cost of the sub-pixel step on the images when none is given.
inline constexpr RefinementCost kDefaultRefineCost = RefinementCost::kZsad;
/// sgm's default refinement window, px: wide enough to average the per-pixel noise of
/// rendered views (see stereo_matcher.cpp); the fixed-point path (refinement_fixed_point.h)
/// runs it at 640 x 480 in a few milliseconds.
inline constexpr int kSgmRefineWindow = 13;

/// Every option of the pipeline. Unset optionals take the method's default.
struct StereoOptions {
    StereoMethod method = StereoMethod::kSgm;
    int max_disparity = 64;  ///< D: disparities 0 .. D-1 are searched
    std::optional<MatchingCost> cost;
    /// bm: the matching window (default 9); asw: the support window (default 21); sgm: not
    /// used (refused).
    std::optional<int> window;
    int census_width = 9;  ///< census window (odd; width * height - 1 <= 64)
    int census_height = 7;
    Aggregation aggregation = Aggregation::kBox;  ///< bm only
    double gaussian_sigma_px = 0.0;               ///< bm gaussian; 0: window / 4
    float truncation = 40.0f;                     ///< AD/BT truncation, grey levels
    std::optional<int> p1;      ///< sgm; default 8 (census; 16 with 5 paths), 4 (ad/bt)
    std::optional<int> p2;      ///< sgm; default 96 (census; 160 with 5 paths), 48 (ad/bt)
    double p2_gradient = 10.0;  ///< sgm; see SgmParams (0: constant P2)
    /// sgm: 8 paths in two sweeps (sgm_sweeps.h, default) or 5 in one pass from the top
    /// (sgm_single_pass.h); other methods: not used (refused).
    std::optional<int> paths;
    double asw_gamma_c = 10.0;          ///< asw; grey levels
    std::optional<double> asw_gamma_p;  ///< asw; default window / 2
    /// The sub-pixel fit; default equiangular for the L1-like costs (sad, ad, bt, census; on
    /// the images: sad, zsad), parabola for the L2-like ones (ncc; on the images: ssd, zncc)
    /// (see disparity_selection.h and subpixel_refinement.h).
    std::optional<Subpixel> subpixel;
    /// > 0: fit on the window cost (refine_cost) of the images over this odd window instead
    /// of the aggregated costs (subpixel_refinement.h); default 13 for sgm, 0 (off) for bm
    /// and asw.
    std::optional<int> refine_window;
    /// The window cost of that fit (default kDefaultRefineCost: gain-invariant).
    std::optional<RefinementCost> refine_cost;
    double uniqueness = 0.0;
    bool lr_check = true;
    double lr_tolerance_px = 1.0;
    /// Default forward, or diagonal when filling (which needs the occluded pixels refused).
    std::optional<LrMode> lr_mode;
    bool fill = false;
    FillOptions fill_options;
    /// The instruction set of every kernel; default sim::simd_level() (DEPTHSIM_SIMD, or the
    /// best this CPU runs). Every level gives the same bits, so to_json (which the leaderboard
    /// records) leaves it out; a caller that wants it recorded writes it apart.
    std::optional<sim::SimdLevel> simd;
};

/// The options with every default resolved; throws sim::UsageError naming the option
/// ("--cost census: not a cost of method asw (ad, bt)") for a combination that is not
/// possible, or a SIMD level (given or from DEPTHSIM_SIMD) this CPU cannot run.
StereoOptions resolve(const StereoOptions& options);

/// The result of matching.
struct StereoResult {
    int width = 0;
    int height = 0;
    /// Left-view disparity, px; +inf where invalid (unless filled).
    std::vector<float> disparity;
    /// Peak-ratio confidence in [0, 1], 0 where invalid.
    std::vector<float> confidence;
    /// 1 where the disparity passed every check (filled pixels are 0).
    std::vector<std::uint8_t> valid;
    int lr_rejected = 0;  ///< pixels removed by the left-right check
    int filled = 0;       ///< pixels filled
};

/// Runs the pipeline on a rectified pair of the same size (checked: InternalError), with
/// options already resolved. Deterministic: the same inputs give the same bits on any
/// number of threads.
StereoResult match_stereo(const GreyImage& left, const GreyImage& right,
                          const StereoOptions& options);

struct StereoBuffers;

/// match_stereo with its buffers kept from one call to the next (census codes, the SGM S
/// volume and line buffers, the check's and the refinement's images, the result): for a
/// sequence of frames of one size (a sensor stand-in, a dataset run) only the first call
/// allocates and page-faults them, as OpenCV's StereoSGBM keeps its buffer. The same bits
/// as match_stereo. One call at a time.
class StereoMatcher {
  public:
    /// `options` must be resolved (checked at the first call).
    explicit StereoMatcher(StereoOptions options);
    ~StereoMatcher();
    StereoMatcher(const StereoMatcher&) = delete;
    StereoMatcher& operator=(const StereoMatcher&) = delete;

    /// match_stereo(left, right, options); the result stays valid until the next call.
    const StereoResult& match(const GreyImage& left, const GreyImage& right);

    const StereoOptions& options() const { return m_options; }

  private:
    StereoOptions m_options;
    std::unique_ptr<StereoBuffers> m_buffers;
    StereoResult m_result;
};

/// The resolved options as JSON for the estimate's sidecar.
nlohmann::json to_json(const StereoOptions& options);

/// Names, for the CLI and the sidecar.
std::string to_string(StereoMethod method);
std::string to_string(MatchingCost cost);
std::string to_string(Subpixel subpixel);
std::string to_string(LrMode mode);

}  // namespace depthsim::estimators::stereo
