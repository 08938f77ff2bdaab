// The built-in estimators as the leaderboard runs them (see run_estimator.h). Each reads
// the frame files with the same readers as its `depthsim estimate` subcommand, runs with
// the suite's options, and converts its output to the scene's kind:
//   stereo            disparity (px) as matched (+inf where invalid)
//   plane_sweep       Z of the reference view; disparity = f b / Z with the rig's
//                     focal_length_px and baseline_m from the left view's sidecar
//   structured_light  Z (m)
//   tof_cw/pulsed     range (m); a direct pulsed camera reads <frame>_histogram.exr

#include "tools/leaderboard/run_estimator.h"

#include "estimators/multiview/view_file.h"
#include "estimators/stereo/stereo_input.h"
#include "estimators/structured_light/sl_capture.h"
#include "estimators/tof/tof_frame.h"
#include "sim/error.h"
#include "sim/frame_io.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>

namespace depthsim::tools::leaderboard {

namespace fs = std::filesystem;
namespace scoring = estimators::scoring;
namespace stereo = estimators::stereo;
namespace sl = estimators::structured_light;
namespace tof = estimators::tof;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

fs::path view_frame(const SuiteScene& scene, const fs::path& frames_dir, const std::string& view,
                    std::int64_t frame) {
    return frames_dir / scene.sensor / view / (sim::frame_stem(frame) + ".exr");
}

std::vector<float> copy_channel(const sim::Frame& frame, const std::string& channel) {
    const auto values = frame.floats(channel);
    return std::vector<float>(values.begin(), values.end());
}

Prediction run_stereo(const EstimatorSpec& spec, const SuiteScene& scene, const fs::path& dir,
                      std::int64_t frame) {
    stereo::StereoView left = stereo::read_stereo_view(view_frame(scene, dir, "left", frame), "");
    stereo::StereoView right = stereo::read_stereo_view(view_frame(scene, dir, "right", frame), "");
    stereo::scale_to_grey(left, right);
    const Clock::time_point start = Clock::now();
    stereo::StereoResult result = stereo::match_stereo(left.image, right.image, spec.stereo);
    Prediction p{result.width,
                 result.height,
                 std::move(result.disparity),
                 seconds_since(start),
                 {{"lr_rejected_pixels", result.lr_rejected}, {"filled_pixels", result.filled}}};
    return p;
}

// Depth -> disparity for a rectified rig: d = f b / Z; an invalid depth stays invalid
// (NaN) rather than becoming the disparity 0 of a point at infinity.
void depth_to_disparity(std::vector<float>& values, const nlohmann::json& sidecar,
                        const std::string& file) {
    const nlohmann::json& rig = sidecar.value("rig", nlohmann::json::object());
    if (!rig.contains("focal_length_px") || !rig.contains("baseline_m")) {
        throw sim::ConfigError(file, "/rig",
                               "must hold focal_length_px and baseline_m (a "
                               "rectified rig) to convert depth to disparity");
    }
    const double fb = rig["focal_length_px"].get<double>() * rig["baseline_m"].get<double>();
    for (float& v : values) {
        v = std::isfinite(v) && v > 0.0f ? static_cast<float>(fb / v)
                                         : std::numeric_limits<float>::quiet_NaN();
    }
}

Prediction run_plane_sweep(const EstimatorSpec& spec, const SuiteScene& scene, const fs::path& dir,
                           std::int64_t frame) {
    std::vector<estimators::CalibratedView> views;
    for (const std::string& v : spec.sweep_views) {
        views.push_back(estimators::read_view_file(view_frame(scene, dir, v, frame), "raw").view);
    }
    const Clock::time_point start = Clock::now();
    estimators::PlaneSweepResult result = estimators::plane_sweep(views, 0, spec.sweep);
    Prediction p{result.width, result.height, std::move(result.depth_m), seconds_since(start), {}};
    if (scene.kind == scoring::MapKind::kDisparity) {
        fs::path sidecar = view_frame(scene, dir, "left", frame);
        sidecar.replace_extension(".json");
        depth_to_disparity(p.values, sim::read_json_file(sidecar.string()), sidecar.string());
    }
    return p;
}

Prediction run_structured_light(const EstimatorSpec& spec, const SuiteScene& scene,
                                const fs::path& dir, std::int64_t frame) {
    const sl::SlInput input =
        sl::read_sl_frame(dir / scene.sensor / (sim::frame_stem(frame) + ".exr"));
    const Clock::time_point start = Clock::now();
    const sim::Frame estimate = sl::estimate_structured_light(
        input.plane_spans(), input.calibration, spec.structured_light);
    return {estimate.width(), estimate.height(), copy_channel(estimate, "Z"), seconds_since(start),
            estimate.metadata().value("statistics", nlohmann::json())};
}

Prediction run_tof_cw(const EstimatorSpec& spec, const SuiteScene& scene, const fs::path& dir,
                      std::int64_t frame) {
    tof::TofFrame input =
        tof::read_tof_frame(dir / scene.sensor / (sim::frame_stem(frame) + ".exr"));
    input.ground_truth_range_m.reset();  // the estimator never sees ground truth
    const Clock::time_point start = Clock::now();
    const tof::CwTofEstimator estimator(input.calibration, spec.tof_cw);
    const sim::Frame estimate = estimator.estimate(input);
    return {estimate.width(), estimate.height(), copy_channel(estimate, "range"),
            seconds_since(start), estimate.metadata().value("statistics", nlohmann::json())};
}

Prediction run_tof_pulsed(const EstimatorSpec& spec, const SuiteScene& scene, const fs::path& dir,
                          std::int64_t frame) {
    const fs::path main = dir / scene.sensor / (sim::frame_stem(frame) + ".exr");
    const fs::path histogram = dir / scene.sensor / (sim::frame_stem(frame) + "_histogram.exr");
    std::error_code ec;
    const tof::FrameFile file = tof::read_frame_file(fs::exists(histogram, ec) ? histogram : main);
    const Clock::time_point start = Clock::now();
    const sim::Frame estimate =
        tof::estimate_pulsed(file.frame, file.metadata, file.metadata_name, spec.tof_pulsed);
    return {estimate.width(), estimate.height(), copy_channel(estimate, "range"),
            seconds_since(start), estimate.metadata().value("statistics", nlohmann::json())};
}

}  // namespace

Prediction run_estimator(const EstimatorSpec& spec, const SuiteScene& scene,
                         const fs::path& frames_dir, std::int64_t frame) {
    switch (spec.type) {
        case EstimatorType::kStereo:
            return run_stereo(spec, scene, frames_dir, frame);
        case EstimatorType::kPlaneSweep:
            return run_plane_sweep(spec, scene, frames_dir, frame);
        case EstimatorType::kStructuredLight:
            return run_structured_light(spec, scene, frames_dir, frame);
        case EstimatorType::kTofCw:
            return run_tof_cw(spec, scene, frames_dir, frame);
        case EstimatorType::kTofPulsed:
            return run_tof_pulsed(spec, scene, frames_dir, frame);
    }
    throw sim::InternalError("run_estimator: unknown estimator type");
}

}  // namespace depthsim::tools::leaderboard
