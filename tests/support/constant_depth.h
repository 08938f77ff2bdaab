#pragma once
// A test's own estimator, "constant_depth": a camera frame in (input "image"), a
// fronto-parallel plane at depth_m out. It shows what adding an estimator takes (this file
// and one registry line) and lets pipeline tests run on an estimator they know exactly.

#include "estimators/estimator.h"
#include "sim/exr_io.h"

#include <algorithm>
#include <memory>

namespace depthsim::testing {

class ConstantDepth final : public estimators::Estimator {
  public:
    explicit ConstantDepth(const sim::Params& block)
        : m_depth_m(block.number("depth_m", sim::Range::positive())) {}
    std::string_view name() const override { return "constant_depth"; }
    std::filesystem::path reference(const estimators::EstimateInputs& inputs) const override {
        return inputs.file("image");
    }
    estimators::Estimate estimate(const estimators::EstimateInputs& inputs) const override {
        const sim::Frame image = sim::read_exr(inputs.file("image"));
        estimators::Estimate e{.maps = sim::Frame(image.width(), image.height()),
                               .kind = estimators::MapKind::kDepth,
                               .map_channel = "Z",
                               .reference = inputs.file("image")};
        const auto z = e.maps.add_float("Z", "m", "the plane's z-depth");
        std::fill(z.begin(), z.end(), static_cast<float>(m_depth_m));
        e.maps.metadata()["statistics"] = {{"valid_pixels", z.size()}};
        return e;
    }
    nlohmann::json options() const override { return {{"depth_m", m_depth_m}}; }

  private:
    double m_depth_m;
};

inline std::unique_ptr<estimators::Estimator> make_constant_depth(const sim::Params& block) {
    return std::make_unique<ConstantDepth>(block);
}

inline const estimators::EstimatorInfo kConstantDepth = {
    "constant_depth",
    "A fronto-parallel plane at depth_m (a test's estimator)",
    {{"image", "A camera frame", "i"}},
    {{"depth_m", estimators::ParamType::kNumber, "The plane's depth, m", "", {}, false, true}},
    {"camera"},
    {estimators::MapKind::kDepth},
    "_constant.exr",
    &make_constant_depth,
};

}  // namespace depthsim::testing
