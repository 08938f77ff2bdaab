// The camera rays of a packet (camera_samples, for_each_camera_sample) against camera_sample,
// which draws one at a time: the same rays and lens geometry to the bit, on every SIMD level
// this CPU runs, for a pinhole and a thin lens, the box and the point filter, and a lens that
// folds, where samples beyond the fold have no ray either way.

#include "sensors/camera/camera_image.h"
#include "sensors/camera/lens.h"
#include "sim/camera_model.h"
#include "sim/sampler.h"
#include "sim/simd.h"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <optional>
#include <vector>

namespace depthsim::sensors {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_sample(const CameraSample& a, const CameraSample& b) {
    for (int c = 0; c < 3; ++c) {
        if (!same_bits(a.ray.origin[c], b.ray.origin[c]) ||
            !same_bits(a.ray.direction[c], b.ray.direction[c])) {
            return false;
        }
    }
    return same_bits(a.geometry, b.geometry);
}

Lens thin_lens() {
    Lens lens;
    lens.model = LensModel::kThinLens;
    lens.image_distance_m = 600.0 * 5e-6;
    lens.focal_length_m = 0.0029;
    lens.focus_distance_m = 1.5;
    lens.aperture = Aperture::disc(1.2e-3);
    return lens;
}

Lens pinhole() {
    Lens lens;
    lens.image_distance_m = 600.0 * 5e-6;
    return lens;
}

TEST(CameraSamples, PacketGivesTheBitsOfOneSampleAtATime) {
    sim::Distortion folding;
    folding.k1 = -0.45;  // folds inside the image's corners
    folding.p1 = 0.001;
    const sim::CameraModel model(96, 64, {60.0, 59.0, 47.5, 31.5, 0.0}, folding);
    SensorArray array;
    array.pitch_m = 5e-6;
    const sim::Affine3d pose = sim::Affine3d(Eigen::Translation3d(0.1, -0.2, 0.3));
    const sim::Sampler sampler(sim::SamplerKind::kZSobol, 3, 2, 1, model.width(), model.height(),
                               4);
    int missing = 0, compared = 0;
    for (const Lens& lens : {pinhole(), thin_lens()}) {
        for (const PixelFilter filter : {PixelFilter::kBox, PixelFilter::kPoint}) {
            for (const sim::SimdLevel level : sim::supported_simd_levels()) {
                SCOPED_TRACE(sim::to_string(level));
                const CameraRays rays{model, lens, array, pose, filter, sampler, 4, level};
                CameraSampleBatch batch;
                for (int j = 0; j < model.height(); ++j) {
                    for (int i = 0; i < model.width(); ++i) {
                        std::vector<std::optional<CameraSample>> expected;
                        for (int s = 0; s < 4; ++s) {
                            sim::SampleSequence sequence = sampler.sequence(i, j, s);
                            expected.push_back(
                                camera_sample(model, lens, array, pose, filter, sequence, i, j));
                        }
                        std::vector<CameraSample> got;
                        for_each_camera_sample(
                            rays, i, j, batch,
                            [&](sim::SampleSequence& sequence, const CameraSample& sample) {
                                EXPECT_EQ(sequence.dimension(), sim::sample_dim::kPath);
                                got.push_back(sample);
                            });
                        std::size_t next = 0;
                        for (const auto& e : expected) {
                            if (!e) {
                                ++missing;
                                continue;
                            }
                            ASSERT_LT(next, got.size()) << i << ", " << j;
                            ASSERT_TRUE(same_sample(got[next++], *e)) << i << ", " << j;
                            ++compared;
                        }
                        ASSERT_EQ(next, got.size()) << i << ", " << j;
                    }
                }
            }
        }
    }
    // Both outcomes occur: the corners beyond the fold have no ray.
    EXPECT_GT(missing, 0);
    EXPECT_GT(compared, missing);
}

}  // namespace
}  // namespace depthsim::sensors
