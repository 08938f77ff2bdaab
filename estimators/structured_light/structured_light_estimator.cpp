// structured_light behind the estimator interface (see structured_light_estimator.h; the
// decoding itself is sl_estimator.h, the inputs sl_capture.h).
//
// Inputs: input (FRAME.exr with its sidecar, or a folder of pattern_<k:03d>.png), calib
// (the calibration JSON of a folder; a frame's is its sidecar). Parameters:
//
// | key                   | type    | default | CLI flag             |
// |-----------------------|---------|---------|----------------------|
// | contrast_sigmas       | number  | 5       | --contrast-sigmas    |
// | min_contrast_dn       | number  | 0       | --min-contrast       |
// | bit_sigmas            | number  | 0 (off) | --bit-sigmas         |
// | min_bit_difference_dn | number  | 0       | --min-bit-difference |
// | modulation_sigmas     | number  | 3       | --modulation-sigmas  |
// | max_gray_mismatch_px  | number  | 1       | --max-gray-mismatch  |
// | use_phase             | boolean | true    | --no-phase           |
// | use_rows              | boolean | true    | --columns-only       |
//
// Output: the channels of sl_estimator.h (Z, proj.u, proj.v, proj.col, proj.row, valid,
// decode.reason); the sidecar adds the input and its calibration.

#include "estimators/structured_light/structured_light_estimator.h"

#include "estimators/structured_light/sl_capture.h"
#include "estimators/structured_light/sl_estimator.h"
#include "estimators/structured_light/sl_score.h"
#include "sim/error.h"

#include <fmt/format.h>

#include <chrono>

namespace depthsim::estimators::structured_light {

namespace fs = std::filesystem;

namespace {

SlEstimatorOptions read_options(const sim::Params& block) {
    SlEstimatorOptions o;
    const sim::Range nn = sim::Range::non_negative();
    o.gray.contrast_sigmas = block.number("contrast_sigmas", o.gray.contrast_sigmas, nn);
    o.gray.min_contrast_dn = block.number("min_contrast_dn", o.gray.min_contrast_dn, nn);
    o.gray.bit_sigmas = block.number("bit_sigmas", o.gray.bit_sigmas, nn);
    o.gray.min_bit_difference_dn =
        block.number("min_bit_difference_dn", o.gray.min_bit_difference_dn, nn);
    o.phase.modulation_sigmas = block.number("modulation_sigmas", o.phase.modulation_sigmas, nn);
    o.phase.max_gray_mismatch_px =
        block.number("max_gray_mismatch_px", o.phase.max_gray_mismatch_px, sim::Range::positive());
    o.use_phase = block.boolean("use_phase", o.use_phase);
    o.use_rows = block.boolean("use_rows", o.use_rows);
    return o;
}

// The capture: a folder with its calibration file, or a frame with its sidecar.
SlInput read_input(const EstimateInputs& inputs) {
    const fs::path input = inputs.file("input");
    std::error_code ec;
    if (fs::is_directory(input, ec)) {
        if (!inputs.has("calib")) {
            throw sim::UsageError(fmt::format(
                "--input {}: a folder of captures needs --calib CALIB.json", input.string()));
        }
        return read_sl_folder(input, inputs.file("calib"));
    }
    if (inputs.has("calib")) {
        throw sim::UsageError(fmt::format(
            "--calib: applies to a folder of captures only (--input {} is a frame file; its "
            "calibration is its sidecar)",
            input.string()));
    }
    if (!fs::exists(input, ec)) {
        throw sim::IoError(fmt::format("{}: no such file or folder", input.string()));
    }
    return read_sl_frame(input);
}

class StructuredLightEstimator final : public Estimator {
  public:
    explicit StructuredLightEstimator(const sim::Params& block)
        : m_options(read_options(block)), m_given(block.json()) {}

    std::string_view name() const override { return "structured_light"; }

    fs::path reference(const EstimateInputs& inputs) const override { return inputs.file("input"); }

    Estimate estimate(const EstimateInputs& inputs) const override {
        SlInput input = read_input(inputs);
        input.truth.reset();  // the estimator never sees ground truth
        const auto start = std::chrono::steady_clock::now();
        sim::Frame maps;
        try {
            maps = estimate_structured_light(input.plane_spans(), input.calibration, m_options);
        } catch (const sim::InternalError&) {
            throw;
        } catch (const sim::Error& error) {
            throw sim::ConfigError(input.source, "", error.what());
        }
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        maps.metadata()["input"] = input.source;
        maps.metadata()["calibration"] = input.metadata;
        return {.maps = std::move(maps),
                .kind = MapKind::kDepth,
                .map_channel = "Z",
                .valid_channel = "valid",
                .confidence_channel = "",  // no confidence
                .reference = inputs.file("input"),
                .seconds = seconds};
    }

    nlohmann::json options() const override {
        nlohmann::json j = {{"use_phase", m_options.use_phase}, {"use_rows", m_options.use_rows}};
        // The decoding thresholds are recorded when the block sets them: suites written
        // before they could be set keep their records.
        for (const auto& [key, value] : m_given.items()) j[key] = value;
        return j;
    }

  private:
    SlEstimatorOptions m_options;
    nlohmann::json m_given;
};

std::unique_ptr<Estimator> make(const sim::Params& block) {
    return std::make_unique<StructuredLightEstimator>(block);
}

// The decoded columns and depth against a rendered frame's proj.u, Z and mask.proj_shadow.
std::optional<TruthCheck> check_truth(const EstimateInputs& inputs, const Estimate& estimate) {
    std::error_code ec;
    if (fs::is_directory(inputs.file("input"), ec)) return std::nullopt;
    const SlInput input = read_sl_frame(inputs.file("input"));
    if (!input.truth) return std::nullopt;
    const SlScore score = score_structured_light(estimate.maps, *input.truth);
    return TruthCheck{to_json(score), "ground truth: " + summary(score)};
}

}  // namespace

const EstimatorInfo& structured_light_estimator() {
    using T = ParamType;
    static const EstimatorInfo info = {
        "structured_light",
        "Depth from a structured-light capture (Gray code, phase shift, triangulation)",
        {
            {"input", "FRAME.exr (sidecar FRAME.json) or a folder of pattern_<k:03d>.png", "i"},
            {"calib",
             "Calibration JSON for a folder input (the sidecar's camera, projector and "
             "patterns keys)",
             "",
             false,
             false,
             "",
             {},
             true},
        },
        {
            {"contrast_sigmas", T::kNumber, "Shadow: white - black below this many noise sigma",
             "5"},
            {"min_contrast_dn", T::kNumber, "Shadow: white - black below this (DN)", "0",
             "--min-contrast"},
            {"bit_sigmas", T::kNumber,
             "Ambiguous: |pattern - inverse| below this many noise sigma for any bit (0: off)",
             "0"},
            {"min_bit_difference_dn", T::kNumber,
             "Ambiguous: |pattern - inverse| below this (DN) for any bit", "0",
             "--min-bit-difference"},
            {"modulation_sigmas", T::kNumber,
             "Phase shift: fringe amplitude below this many noise sigma is refused", "3"},
            {"max_gray_mismatch_px", T::kNumber,
             "Phase shift: refuse where the unwrapped coordinate is further from the Gray-code "
             "index (projector px)",
             "1", "--max-gray-mismatch"},
            {"use_phase", T::kBoolean, "Ignore phase-shift images (Gray code only)", "true",
             "--no-phase", true},
            {"use_rows", T::kBoolean,
             "Triangulate from columns only (ray-sheet) even when rows are decoded", "true",
             "--columns-only", true},
        },
        {"structured_light"},
        {MapKind::kDepth},
        "_sl_estimate.exr",
        &make,
        &check_truth,
    };
    return info;
}

}  // namespace depthsim::estimators::structured_light
