// Structured-light benchmark (issue 5): Gray-code decoding of a captured stack (columns
// and rows, with inverses, white and black) at 640x480 and 1280x720 against OpenCV's
// cv::structured_light::GrayCodePattern on the same 8-bit images in the same run:
//
//   decode()      OpenCV's API decodes a camera pair (it needs two cameras for its
//                 disparity step); both are given the same images, and ours decodes the
//                 same two stacks (two calls) so both sides do the same decoding work;
//   per camera    one camera's shadow mask (white - black > black threshold) plus
//                 getProjPixel() for every unshadowed pixel, against one decode_gray().
//
// The images are a tilted chequered plane seen through a distorted camera and projector
// with shot, read and 8-bit quantisation noise (tests/support/sl_synthetic.h), projector
// resolution = camera resolution. Both decoders use OpenCV's thresholds (black 40 DN, white
// 5 DN; ours: min_contrast 40.5 DN as OpenCV's test is strict, min_bit_difference 5 DN,
// noise-relative thresholds off), so they must agree on every pixel: the benchmark reports
// the agreement of the valid masks and of the decoded columns and rows, and exits non-zero
// if they differ on more than 0.01% of the pixels (then the timings would not compare
// the same result). It never fails on time.
//
//   depthsim_bench_structured_light [--quick] [--reps N]
//
//   --quick   160x120 only, 1 repetition (a CTest smoke run)
//   --reps N  timed repetitions (default 5; median and minimum reported)

#include "estimators/structured_light/gray_decoder.h"
#include "sim/error.h"
#include "tests/bench/bench_timing.h"
#include "tests/support/sl_synthetic.h"

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/structured_light.hpp>
#include <tbb/global_control.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace depthsim::bench {
namespace {

namespace sl = estimators::structured_light;

struct Images {
    int width = 0;
    int height = 0;
    sensors::PatternStack stack;
    std::vector<std::vector<float>> planes;  // stack order, 8-bit values as float
    std::vector<cv::Mat> cv_patterns;        // OpenCV's order: col bits (+inv), row bits (+inv)
    cv::Mat white;
    cv::Mat black;
};

Images make_images(int width, int height) {
    testing::SlRig rig;
    const double scale = width / 240.0;
    rig.width = width;
    rig.height = height;
    rig.camera_k = {220.0 * scale, 221.0 * scale, (width - 1) / 2.0, (height - 1) / 2.0, 0.0};
    rig.projector_width = width;
    rig.projector_height = height;
    rig.projector_k = {240.0 * scale, 240.0 * scale, (width - 1) / 2.0, (height - 1) / 2.0, 0.0};
    testing::SlNoise noise;
    noise.enabled = true;
    noise.gain_dn_per_e = 0.035;  // white on albedo 0.9: ~200 DN of 255
    noise.black_level_dn = 4.0;
    noise.adc_max_dn = 255.0;
    const testing::SlSynthetic capture = testing::render_plane(rig, noise);
    Images im;
    im.width = width;
    im.height = height;
    im.stack =
        sensors::pattern_stack_from_json({{"patterns", rig.patterns}}, "bench", width, height);
    im.planes = capture.planes;
    const auto to_mat = [&](int k) {
        cv::Mat m(height, width, CV_8U);
        for (int j = 0; j < height; ++j) {
            for (int i = 0; i < width; ++i) {
                m.at<std::uint8_t>(j, i) = static_cast<std::uint8_t>(
                    im.planes[k][static_cast<std::size_t>(j) * width + i]);
            }
        }
        return m;
    };
    const sl::GrayLayout layout = sl::gray_layout(im.stack);
    for (const sl::GrayAxisLayout* axis : {&layout.columns, &layout.rows}) {
        for (std::size_t b = 0; b < axis->bits.size(); ++b) {
            im.cv_patterns.push_back(to_mat(axis->bits[b]));
            im.cv_patterns.push_back(to_mat(axis->inverses[b]));
        }
    }
    im.white = to_mat(layout.white);
    im.black = to_mat(layout.black);
    return im;
}

sl::GrayDecoding decode_ours(const Images& im) {
    std::vector<std::span<const float>> planes(im.planes.begin(), im.planes.end());
    sl::GrayDecodeOptions options;
    options.contrast_sigmas = 0.0;
    options.bit_sigmas = 0.0;
    options.min_contrast_dn = 40.5;
    options.min_bit_difference_dn = 5.0;
    return sl::decode_gray(planes, im.width, im.height, sl::gray_layout(im.stack), {}, options);
}

cv::Ptr<cv::structured_light::GrayCodePattern> make_opencv(const Images& im) {
    cv::Ptr<cv::structured_light::GrayCodePattern> g =
        cv::structured_light::GrayCodePattern::create(im.width, im.height);
    g->setBlackThreshold(40);
    g->setWhiteThreshold(5);
    return g;
}

// OpenCV per camera: shadow mask and getProjPixel, as decode() does for each camera.
std::vector<cv::Point> decode_opencv_camera(const Images& im,
                                            const cv::structured_light::GrayCodePattern& g) {
    std::vector<cv::Point> out(static_cast<std::size_t>(im.width) * im.height, cv::Point(-1, -1));
    for (int j = 0; j < im.height; ++j) {
        for (int i = 0; i < im.width; ++i) {
            if (im.white.at<std::uint8_t>(j, i) - im.black.at<std::uint8_t>(j, i) <= 40) continue;
            cv::Point p;
            if (g.getProjPixel(im.cv_patterns, i, j, p)) continue;  // true = error
            out[static_cast<std::size_t>(j) * im.width + i] = p;
        }
    }
    return out;
}

struct Agreement {
    double mask = 0.0;    // share of pixels where both agree on valid / refused
    double values = 0.0;  // share of both-valid pixels with equal column and row
    std::size_t valid = 0;
};

Agreement compare(const sl::GrayDecoding& ours, const std::vector<cv::Point>& cv) {
    Agreement a;
    std::size_t same_mask = 0;
    std::size_t both = 0;
    std::size_t same = 0;
    for (std::size_t p = 0; p < cv.size(); ++p) {
        // OpenCV refuses a pixel whose row fails; ours keeps its column (the row is -1).
        const bool ours_valid =
            ours.reason[p] == sl::DecodeReason::kValid && ours.rows.index[p] >= 0;
        const bool cv_valid = cv[p].x >= 0;
        same_mask += ours_valid == cv_valid;
        if (!ours_valid || !cv_valid) continue;
        ++both;
        same += ours.columns.index[p] == cv[p].x && ours.rows.index[p] == cv[p].y;
    }
    a.mask = static_cast<double>(same_mask) / static_cast<double>(cv.size());
    a.values = both == 0 ? 1.0 : static_cast<double>(same) / static_cast<double>(both);
    a.valid = both;
    return a;
}

bool run_size(int width, int height, int reps) {
    const Images im = make_images(width, height);
    const auto opencv = make_opencv(im);
    const Agreement a = compare(decode_ours(im), decode_opencv_camera(im, *opencv));
    std::printf(
        "%dx%d (%zu images, %zu pixels decoded by both): valid masks agree on %.4f%%, "
        "columns and rows on %.4f%%\n",
        width, height, im.planes.size(), a.valid, 100.0 * a.mask, 100.0 * a.values);

    const std::vector<std::vector<cv::Mat>> pair = {im.cv_patterns, im.cv_patterns};
    const std::vector<cv::Mat> whites = {im.white, im.white};
    const std::vector<cv::Mat> blacks = {im.black, im.black};
    for (int threads : one_and_all_threads()) {
        tbb::global_control control(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
        cv::setNumThreads(threads);
        std::vector<double> ours_pair, cv_pair, ours_one, cv_one;
        for (int r = 0; r < reps; ++r) {
            ours_pair.push_back(time_ms([&] {
                decode_ours(im);
                decode_ours(im);
            }));
            cv_pair.push_back(time_ms([&] {
                cv::Mat disparity;
                opencv->decode(pair, disparity, blacks, whites,
                               cv::structured_light::DECODE_3D_UNDERWORLD);
            }));
            ours_one.push_back(time_ms([&] { decode_ours(im); }));
            cv_one.push_back(time_ms([&] { decode_opencv_camera(im, *opencv); }));
        }
        const Timing op = summarize(ours_pair), cp = summarize(cv_pair);
        const Timing o1 = summarize(ours_one), c1 = summarize(cv_one);
        std::printf(
            "  %d thread(s): decode() pair: ours %.2f ms (min %.2f), OpenCV %.1f ms "
            "(min %.1f), ratio %.0fx\n",
            threads, op.median_ms, op.min_ms, cp.median_ms, cp.min_ms, cp.median_ms / op.median_ms);
        std::printf(
            "  %d thread(s): per camera:   ours %.2f ms (min %.2f), OpenCV %.1f ms "
            "(min %.1f), ratio %.0fx\n",
            threads, o1.median_ms, o1.min_ms, c1.median_ms, c1.min_ms, c1.median_ms / o1.median_ms);
    }
    return a.mask >= 0.9999 && a.values >= 0.9999;
}

int run(int argc, char** argv) {
    bool quick = false;
    int reps = 5;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--quick") {
            quick = true;
        } else if (arg == "--reps" && i + 1 < argc) {
            reps = parse_count(arg, argv[++i]);
        } else {
            throw sim::UsageError(
                fmt::format("unknown argument '{}' (expected --quick, --reps N)", arg));
        }
    }
    bool ok = true;
    if (quick) {
        ok = run_size(160, 120, 1);
    } else {
        ok = run_size(640, 480, reps) && ok;
        ok = run_size(1280, 720, reps) && ok;
    }
    if (!ok)
        std::printf("FAILED: the decoders disagree, the timings do not compare the same work\n");
    return ok ? 0 : 1;
}

}  // namespace
}  // namespace depthsim::bench

int main(int argc, char** argv) {
    try {
        return depthsim::bench::run(argc, argv);
    } catch (const depthsim::sim::Error& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    }
}
