// Our SGM side by side with OpenCV's StereoSGBM (the reference implementation) on the same
// synthetic 8-bit pairs: a box in front of a plane, with and without image noise, and a
// sub-pixel plane. Our bad-1.0 over the non-occluded pixels must be no worse than SGBM's.

#include "estimators/stereo/disparity_error.h"
#include "estimators/stereo/stereo_matcher.h"
#include "tests/support/stereo_pairs.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

namespace depthsim::testing {
namespace {

namespace st = estimators::stereo;

cv::Mat to_mat(const st::GreyImage& image) {
    cv::Mat m(image.height, image.width, CV_8UC1);
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(image.at(x, y));
        }
    }
    return m;
}

// SGBM with the parameters OpenCV's own stereo_match sample uses for grey images.
std::vector<float> sgbm(const StereoPair& p, int disparities) {
    const int block = 5;
    auto matcher =
        cv::StereoSGBM::create(0, disparities, block, 8 * block * block, 32 * block * block, 1, 63,
                               10, 0, 0, cv::StereoSGBM::MODE_SGBM);
    cv::Mat disp;
    matcher->compute(to_mat(p.left), to_mat(p.right), disp);
    std::vector<float> out(p.truth.size());
    for (int y = 0; y < disp.rows; ++y) {
        for (int x = 0; x < disp.cols; ++x) {
            const short v = disp.at<short>(y, x);
            out[static_cast<std::size_t>(y) * disp.cols + x] =
                v < 0 ? std::numeric_limits<float>::infinity() : v / 16.0f;  // 4 fraction bits
        }
    }
    return out;
}

struct Comparison {
    double ours = 0.0;
    double opencv = 0.0;
};

Comparison compare(const PairSpec& spec, double noise) {
    StereoPair p = make_pair(spec);
    add_noise(p.left, noise, 91);
    add_noise(p.right, noise, 92);
    p.left = quantise8(p.left);
    p.right = quantise8(p.right);
    // SGBM leaves its first numDisparities columns unmatched; score both where both match.
    for (int y = 0; y < spec.height; ++y) {
        for (int x = 0; x < 32; ++x) p.nonocc[static_cast<std::size_t>(y) * spec.width + x] = 0.0f;
    }
    st::StereoOptions o;
    o.max_disparity = 32;
    o = st::resolve(o);
    const st::StereoResult r = st::match_stereo(p.left, p.right, o);
    const auto ours = st::score_disparity(r.disparity, p.truth, p.nonocc);
    const auto theirs = st::score_disparity(sgbm(p, 32), p.truth, p.nonocc);
    return {ours.bad_1, theirs.bad_1};
}

PairSpec box_scene() {
    PairSpec spec;
    spec.width = 200;
    spec.height = 150;
    spec.background = 5.0;
    spec.foreground = 19.0;
    spec.box = {80, 40, 150, 110};
    return spec;
}

TEST(StereoVsOpenCv, BoxSceneBad1NoWorseThanSgbm) {
    const Comparison c = compare(box_scene(), 0.0);
    RecordProperty("ours_bad1", std::to_string(c.ours));
    RecordProperty("sgbm_bad1", std::to_string(c.opencv));
    EXPECT_LE(c.ours, c.opencv) << "ours " << c.ours << " SGBM " << c.opencv;
}

TEST(StereoVsOpenCv, NoisyBoxSceneBad1NoWorseThanSgbm) {
    const Comparison c = compare(box_scene(), 6.0);
    EXPECT_LE(c.ours, c.opencv) << "ours " << c.ours << " SGBM " << c.opencv;
}

TEST(StereoVsOpenCv, SubpixelPlaneBad1NoWorseThanSgbm) {
    PairSpec spec = box_scene();
    spec.foreground = 0.0;
    spec.background = 9.6;
    const Comparison c = compare(spec, 3.0);
    EXPECT_LE(c.ours, c.opencv) << "ours " << c.ours << " SGBM " << c.opencv;
}

}  // namespace
}  // namespace depthsim::testing
