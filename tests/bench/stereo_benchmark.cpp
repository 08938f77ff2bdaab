// Stereo benchmark (the stereo issue's): our SGM against OpenCV's StereoSGBM in
// MODE_SGBM_3WAY (3 paths: along the row both ways and from above, one pass) and MODE_HH (8
// paths) (blockSize 5, P1/P2 as OpenCV's sample, disp12MaxDiff 1, uniquenessRatio 10) on the
// same 8-bit 640x480 pairs in the same run, with 64 and 128 disparities, on 1 thread and all
// threads (cv::setNumThreads, tbb::task_arena): median and minimum time and bad-1.0 over the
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
// matcher object keeps its own); an untimed first run allocates them.
//
// The pair is synthetic (tests/estimators/stereo_pairs.h): a value-noise textured plane at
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
#include "tests/bench/bench_timing.h"
#include "tests/estimators/stereo_pairs.h"

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <tbb/task_arena.h>

#include <cstdio>
#include <cstring>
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
        for (int x = 0; x < disparities && x < width; ++x) p.nonocc[static_cast<std::size_t>(y) * width + x] = 0.0f;
    }
    return p;
}

cv::Mat to_mat(const st::GreyImage& image) {
    cv::Mat m(image.height, image.width, CV_8UC1);
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(image.at(x, y));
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
    std::printf("  %-22s %2d thr  median %8.1f ms  min %8.1f ms  bad-1.0 %6.2f%%  avg err %.3f px\n",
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
            std::printf("  %-16s %2d thr  time x%.2f (%.1f vs %.1f ms)  bad-1.0 %.2f%% vs %.2f%%  %s\n",
                        pair.c_str(), ours.threads,
                        ours.timing.median_ms / ref.timing.median_ms, ours.timing.median_ms,
                        ref.timing.median_ms, 100 * ours.bad1, 100 * ref.bad1,
                        ours.timing.median_ms < ref.timing.median_ms && ours.bad1 < ref.bad1
                            ? "faster, lower error"
                            : "target not met");
        }
    }
    std::fflush(stdout);
}

bool run_case(int width, int height, int disparities, int reps, bool ours_only,
              const std::string& only) {
    const StereoPair p = bench_pair(width, height, disparities);
    std::printf("%dx%d, %d disparities\n", width, height, disparities);
    std::vector<Row> rows;
    bool ok = true;
    st::StereoOptions fast;
    fast.paths = 5;
    for (const auto& [name, profile] : {std::pair{"depthsim sgm", st::StereoOptions{}},
                                        std::pair{"depthsim sgm5", fast}}) {
        if (!only.empty() && only != std::string(name).substr(9)) continue;
        st::StereoOptions o = profile;
        o.max_disparity = disparities;
        o = st::resolve(o);
        std::vector<float> reference;
        for (int threads : one_and_all_threads()) {
            tbb::task_arena arena(threads);
            std::vector<double> ms;
            st::StereoMatcher matcher(o);
            const st::StereoResult* result = nullptr;
            arena.execute([&] {
                for (int i = 0; i < reps + 1; ++i) {  // one untimed warm-up
                    const double t = time_ms([&] { result = &matcher.match(p.left, p.right); });
                    if (i > 0) ms.push_back(t);
                    if (reference.empty()) reference = result->disparity;
                    if (std::memcmp(reference.data(), result->disparity.data(), reference.size() * 4) != 0) {
                        std::printf("FAIL: %s gave different bits on repeated runs\n", name);
                        ok = false;
                    }
                }
            });
            const auto s = st::score_disparity(result->disparity, p.truth, p.nonocc);
            rows.push_back({name, threads, summarize(ms), s.bad_1, s.average_error_px});
            print(rows.back());
            if (s.bad_1 > 0.10) {
                std::printf("FAIL: %s bad-1.0 %.2f%% > 10%%\n", name, 100 * s.bad_1);
                ok = false;
            }
        }
    }
    if (ours_only) return ok;
    const cv::Mat l = to_mat(p.left), r = to_mat(p.right);
    const int block = 5;
    for (const auto& [mode, name] : {std::pair{int(cv::StereoSGBM::MODE_SGBM_3WAY), "opencv SGBM_3WAY"},
                                     std::pair{int(cv::StereoSGBM::MODE_HH), "opencv HH"}}) {
        auto matcher = cv::StereoSGBM::create(0, disparities, block, 8 * block * block,
                                              32 * block * block, 1, 63, 10, 0, 0, mode);
        for (int threads : one_and_all_threads()) {
            cv::setNumThreads(threads);
            std::vector<double> ms;
            cv::Mat disp;
            for (int i = 0; i < reps + 1; ++i) {
                const double t = time_ms([&] { matcher->compute(l, r, disp); });
                if (i > 0) ms.push_back(t);
            }
            const auto s = st::score_disparity(from_cv(disp), p.truth, p.nonocc);
            rows.push_back({name, threads, summarize(ms), s.bad_1, s.average_error_px});
            print(rows.back());
            if (mode == cv::StereoSGBM::MODE_HH) break;  // HH runs on one thread in OpenCV
        }
    }
    cv::setNumThreads(-1);
    print_comparison(rows);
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
                    throw depthsim::sim::UsageError(fmt::format("--profile: sgm or sgm5, got {}", only));
                }
            } else if (a == "--reps" && i + 1 < argc) {
                reps = parse_count("--reps", argv[++i]);
            } else {
                throw depthsim::sim::UsageError(fmt::format("unknown argument {}", a));
            }
        }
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
