// Stereo benchmark (the stereo issue's): our SGM against OpenCV's StereoSGBM in
// MODE_SGBM_3WAY (3 paths: along the row both ways and from above, one pass) and MODE_HH (8
// paths) (blockSize 5, P1/P2 as OpenCV's sample, disp12MaxDiff 1, uniquenessRatio 10) on the
// same 8-bit 640x480 pairs in the same run, with 64 and 128 disparities, on 1 thread and all
// threads (cv::setNumThreads, tbb::task_arena), every variant in turn, an untimed and a timed
// frame per round (a change of the machine's load falls on all alike, and each timed frame
// finds the caches warm from its own variant): median and minimum time and bad-1.0 over the
// non-occluded pixels that both can match (x >= the number of disparities: SGBM leaves those
// columns empty). Ours, census 9x7 and the forward left-right check in both profiles:
//
//   depthsim sgm    the default: 8 paths in two sweeps, the 13x13 zero-mean SAD sub-pixel
//                   step on the images
//   depthsim sgm5   --paths 5: 5 paths in one pass from the top, in 2 stripes at 480 rows
//                   that run in parallel (no S volume, census P1/P2 16/160), the same
//                   sub-pixel step
//
// Each runs as a StereoMatcher, which keeps its buffers from frame to frame (as OpenCV's
// matcher object keeps its own); an untimed first run allocates them. Ours run at the SIMD
// level of sim::simd_level() (DEPTHSIM_SIMD=scalar|avx2|avx512 to compare levels), printed
// with each case.
//
// The pair is synthetic (tests/support/stereo_pairs.h): a value-noise textured plane at
// a fractional disparity with a textured box in front of it, uniform noise of +/- 3 grey
// levels, rounded to 8 bits; the ground truth is exact.
//
//   depthsim_bench_stereo [--quick] [--reps N] [--ours-only] [--profile sgm|sgm5]
//
//   --quick      160x120 and 1 repetition (a CTest smoke run)
//   --reps N     timed repetitions of every variant (default 5)
//   --ours-only  only our SGM (for a profiler)
//   --profile P  only this profile of ours (with OpenCV unless --ours-only)
//
// The exit status is non-zero only on bad arguments, if a repeated run of ours gives
// different bits, or if our bad-1.0 exceeds 10% (a wrong result, not a slow one).

#include "estimators/stereo/disparity_error.h"
#include "estimators/stereo/stereo_matcher.h"
#include "sim/error.h"
#include "sim/simd.h"
#include "tests/bench/bench_timing.h"
#include "tests/support/stereo_pairs.h"

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace depthsim::bench {
namespace {

namespace st = estimators::stereo;
using testing::StereoPair;

StereoPair bench_pair(int width, int height, int disparities) {
    testing::PairSpec spec;
    spec.width = width;
    spec.height = height;
    spec.background = 0.18 * disparities + 0.3;
    spec.foreground = 0.78 * disparities + 0.6;
    spec.box = {width * 2 / 5, height / 4, width * 4 / 5, height * 3 / 4};
    StereoPair p = testing::make_pair(spec);
    testing::add_noise(p.left, 3.0, 11);
    testing::add_noise(p.right, 3.0, 12);
    p.left = testing::quantise8(p.left);
    p.right = testing::quantise8(p.right);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < disparities && x < width; ++x)
            p.nonocc[static_cast<std::size_t>(y) * width + x] = 0.0f;
    }
    return p;
}

cv::Mat to_mat(const st::GreyImage& image) {
    cv::Mat m(image.height, image.width, CV_8UC1);
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x)
            m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(image.at(x, y));
    }
    return m;
}

std::vector<float> from_cv(const cv::Mat& disp) {
    std::vector<float> out(static_cast<std::size_t>(disp.rows) * disp.cols);
    for (int y = 0; y < disp.rows; ++y) {
        for (int x = 0; x < disp.cols; ++x) {
            const short v = disp.at<short>(y, x);
            out[static_cast<std::size_t>(y) * disp.cols + x] = v < 0 ? INFINITY : v / 16.0f;
        }
    }
    return out;
}

struct Row {
    std::string name;
    int threads = 0;
    Timing timing;
    double bad1 = 0.0;
    double avg = 0.0;
};

void print(const Row& r) {
    std::printf(
        "  %-22s %2d thr  median %8.1f ms  min %8.1f ms  bad-1.0 %6.2f%%  avg err %.3f px\n",
        r.name.c_str(), r.threads, r.timing.median_ms, r.timing.min_ms, 100 * r.bad1, r.avg);
    std::fflush(stdout);
}

// The summary line per profile of ours, case and thread count: our time as a fraction of
// each OpenCV mode's (< 1: faster) and the bad-1.0 of both. HH runs on one thread in OpenCV,
// so it is compared with our 1-thread time only.
void print_comparison(const std::vector<Row>& rows) {
    for (const Row& ours : rows) {
        if (ours.name.rfind("depthsim", 0) != 0) continue;
        for (const Row& ref : rows) {
            if (ref.name.rfind("opencv", 0) != 0 || ref.threads != ours.threads) continue;
            const std::string pair = ours.name.substr(9) + "/" + ref.name.substr(7);
            std::printf(
                "  %-16s %2d thr  time x%.2f (%.1f vs %.1f ms)  bad-1.0 %.2f%% vs %.2f%%  %s\n",
                pair.c_str(), ours.threads, ours.timing.median_ms / ref.timing.median_ms,
                ours.timing.median_ms, ref.timing.median_ms, 100 * ours.bad1, 100 * ref.bad1,
                ours.timing.median_ms < ref.timing.median_ms && ours.bad1 < ref.bad1
                    ? "faster, lower error"
                    : "target not met");
        }
    }
    std::fflush(stdout);
}

// One variant timed in turn with the others: a frame of ours (a StereoMatcher in an arena of
// `threads`) or of OpenCV's.
struct Variant {
    std::string name;
    int threads = 0;
    std::function<const std::vector<float>&()> run;  // one frame; its disparities
    std::vector<double> ms;
    std::vector<float> first;  // ours: the first frame's bits, which every frame must repeat
};

bool run_case(int width, int height, int disparities, int reps, bool ours_only,
              const std::string& only) {
    const StereoPair p = bench_pair(width, height, disparities);
    std::printf("%dx%d, %d disparities, SIMD level %s\n", width, height, disparities,
                sim::to_string(sim::simd_level()).c_str());
    st::StereoOptions fast;
    fast.paths = 5;
    const cv::Mat l = to_mat(p.left), r = to_mat(p.right);
    const int block = 5;
    std::vector<Row> rows;
    bool ok = true;
    for (int threads : one_and_all_threads()) {
        // Every variant runs in each round, in turn, so a change of the machine's load (its
        // second core is shared) falls on all of them alike.
        tbb::task_arena arena(threads);
        std::vector<std::unique_ptr<st::StereoMatcher>> matchers;
        std::vector<Variant> variants;
        std::vector<float> cv_result;
        cv::Mat disp;
        for (const auto& [name, profile] :
             {std::pair{"depthsim sgm", st::StereoOptions{}}, std::pair{"depthsim sgm5", fast}}) {
            if (!only.empty() && only != std::string(name).substr(9)) continue;
            st::StereoOptions o = profile;
            o.max_disparity = disparities;
            matchers.push_back(std::make_unique<st::StereoMatcher>(st::resolve(o)));
            st::StereoMatcher* m = matchers.back().get();
            variants.push_back({name,
                                threads,
                                [&, m]() -> const std::vector<float>& {
                                    const st::StereoResult* result = nullptr;
                                    arena.execute([&] { result = &m->match(p.left, p.right); });
                                    return result->disparity;
                                },
                                {},
                                {}});
        }
        std::vector<cv::Ptr<cv::StereoSGBM>> sgbm;
        if (!ours_only) {
            for (const auto& [mode, name] :
                 {std::pair{int(cv::StereoSGBM::MODE_SGBM_3WAY), "opencv SGBM_3WAY"},
                  std::pair{int(cv::StereoSGBM::MODE_HH), "opencv HH"}}) {
                if (mode == cv::StereoSGBM::MODE_HH && threads > 1)
                    continue;  // HH runs on one thread in OpenCV
                sgbm.push_back(cv::StereoSGBM::create(0, disparities, block, 8 * block * block,
                                                      32 * block * block, 1, 63, 10, 0, 0, mode));
                cv::StereoSGBM* m = sgbm.back().get();
                variants.push_back({name,
                                    threads,
                                    [&, m]() -> const std::vector<float>& {
                                        m->compute(l, r, disp);
                                        cv_result = from_cv(disp);
                                        return cv_result;
                                    },
                                    {},
                                    {}});
            }
        }
        cv::setNumThreads(threads);
        for (int i = 0; i < reps; ++i) {
            for (Variant& v : variants) {
                // An untimed frame first: the timed one finds the caches as a stream of
                // frames of this variant alone leaves them, not as the other variants did.
                v.run();
                const std::vector<float>* d = nullptr;
                v.ms.push_back(time_ms([&] { d = &v.run(); }));
                if (v.name.rfind("depthsim", 0) != 0) continue;
                if (v.first.empty()) v.first = *d;
                if (std::memcmp(v.first.data(), d->data(), v.first.size() * 4) != 0) {
                    std::printf("FAIL: %s gave different bits on repeated runs\n", v.name.c_str());
                    ok = false;
                }
            }
        }
        for (Variant& v : variants) {
            const std::vector<float>& d = v.name.rfind("depthsim", 0) == 0 ? v.first : v.run();
            const auto s = st::score_disparity(d, p.truth, p.nonocc);
            rows.push_back({v.name, threads, summarize(v.ms), s.bad_1, s.average_error_px});
            if (v.name.rfind("depthsim", 0) == 0 && s.bad_1 > 0.10) {
                std::printf("FAIL: %s bad-1.0 %.2f%% > 10%%\n", v.name.c_str(), 100 * s.bad_1);
                ok = false;
            }
        }
    }
    cv::setNumThreads(-1);
    // Grouped by variant, in the order they ran.
    std::vector<std::string> order;
    for (const Row& row : rows) {
        if (std::find(order.begin(), order.end(), row.name) == order.end())
            order.push_back(row.name);
    }
    auto rank = [&](const Row& row) {
        return std::find(order.begin(), order.end(), row.name) - order.begin();
    };
    std::stable_sort(rows.begin(), rows.end(),
                     [&](const Row& a, const Row& b) { return rank(a) < rank(b); });
    for (const Row& row : rows) print(row);
    if (!ours_only) print_comparison(rows);
    return ok;
}

}  // namespace
}  // namespace depthsim::bench

int main(int argc, char** argv) {
    using namespace depthsim::bench;
    bool quick = false, ours_only = false;
    std::string only;
    int reps = 5;
    try {
        for (int i = 1; i < argc; ++i) {
            const std::string a = argv[i];
            if (a == "--quick") {
                quick = true;
            } else if (a == "--ours-only") {
                ours_only = true;
            } else if (a == "--profile" && i + 1 < argc) {
                only = argv[++i];
                if (only != "sgm" && only != "sgm5") {
                    throw depthsim::sim::UsageError(
                        fmt::format("--profile: sgm or sgm5, got {}", only));
                }
            } else if (a == "--reps" && i + 1 < argc) {
                reps = parse_count("--reps", argv[++i]);
            } else {
                throw depthsim::sim::UsageError(fmt::format("unknown argument {}", a));
            }
        }
        depthsim::sim::simd_level();  // a bad DEPTHSIM_SIMD is refused here, as an argument
    } catch (const depthsim::sim::Error& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    }
    if (quick) reps = 1;
    const int w = quick ? 160 : 640, h = quick ? 120 : 480;
    bool ok = true;
    for (int d : {64, 128}) {
        if (quick && d > 64) break;
        ok = run_case(w, h, quick ? 32 : d, reps, ours_only, only) && ok;
    }
    return ok ? 0 : 1;
}
