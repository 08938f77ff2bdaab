#pragma once
// A continuous-wave ToF frame as the estimator reads it: the raw tap channels of an EXR
// written by the CW-ToF sensor (or by anything else that follows its format), and the
// calibration from its JSON sidecar.
//
//   FRAME.exr   uint32 channels tof.f<i>.tap<k> (DN), frequency i = 0..F-1, tap k = 0..N-1;
//               float32 `range` (m, ground truth) is kept for scoring when present; every
//               other channel (Z, mpi.*, ...) is ignored
//   FRAME.json  the sidecar; when absent, the same JSON from the EXR header attribute
//               depthsim/metadata. Keys read (the table is in tof_frame.cpp):
//                 sensor_type  "tof_cw"
//                 width, height  equal to the EXR's
//                 tof  {modulation_hz [F], taps N, tap_phase_deg [N], black_level_dn,
//                       gain_dn_per_e, adc_max_dn, emitter_offset_m [3]; optional
//                       waveform, exposure_s [F], speed_of_light_m_s}
//                 sensor/pixel  optional {read_noise_e, full_well_e, saturation}: the
//                       resolved pixel block of the scene file, for noise and saturation
//                 intrinsics, distortion  only when emitter_offset_m is not zero
//               Other keys are ignored: a sidecar may carry more than the estimator needs.
//
// Every check throws sim::ConfigError naming the file, the JSON path and the expectation
// ("000000.json: /tof/taps: must be an integer in [3, 64], got 2"); an unreadable EXR or
// sidecar throws sim::IoError naming the path.

#include "sim/camera_model.h"
#include "sim/frame.h"
#include "sim/math.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace depthsim::estimators::tof {

/// The sidecar's "tof" block (and pixel noise), validated; SI units, tap phases in radians.
struct TofCalibration {
    std::vector<double> modulation_hz;  ///< f_i, Hz, > 0; 1 to kMaxFrequencies values
    std::vector<double> tap_phase_rad;  ///< theta_k, rad; N >= 3 values, >= 3 distinct
    std::string waveform = "sine";      ///< recorded; the inversion uses the first harmonic
    std::vector<double> exposure_s;     ///< per frequency, s; recorded (empty if absent)
    double black_level_dn = 0.0;        ///< DN added before the ADC
    double gain_dn_per_e = 1.0;         ///< K, DN per electron
    double adc_max_dn = 4095.0;         ///< largest DN of the ADC
    /// A tap at or above this DN is saturated: adc_max_dn, or lower when the full well
    /// (black + K (full_well_e - 3 read_noise_e)) clips first.
    double saturation_dn = 4095.0;
    double read_noise_e = 0.0;                         ///< temporal read noise per sample, e- rms
    sim::Vec3d emitter_offset_m = sim::Vec3d::Zero();  ///< emitter in the camera frame, m
    double speed_of_light_m_s = 299792458.0;           ///< c, m/s

    /// Number of modulation frequencies F.
    std::size_t frequency_count() const { return modulation_hz.size(); }
    /// Number of correlation samples N per frequency.
    std::size_t tap_count() const { return tap_phase_rad.size(); }
};

/// An EXR read with its metadata and where that came from, before any interpretation.
struct FrameFile {
    sim::Frame frame;
    nlohmann::json metadata;    ///< FRAME.json, else the EXR header's depthsim/metadata
    std::string exr_name;       ///< the EXR's path as given (for messages)
    std::string metadata_name;  ///< the sidecar's path, or "<exr> (header depthsim/metadata)"
};

/// A CW-ToF frame: calibration, metadata and the raw taps, immutable once read.
struct TofFrame {
    int width = 0;
    int height = 0;
    TofCalibration calibration;
    /// The pixel rays, present only when the emitter is off the camera centre.
    std::optional<sim::CameraModel> camera;
    nlohmann::json metadata;    ///< the whole sidecar
    std::string exr_name;       ///< the EXR's path (for outputs and messages)
    std::string metadata_name;  ///< where the metadata came from, for messages
    /// Tap planes, index i * N + k, row-major width x height DN values.
    std::vector<std::vector<std::uint32_t>> taps;
    /// The input's ground-truth `range` channel (m), if it has one: for scoring only, the
    /// estimator never reads it.
    std::optional<std::vector<float>> ground_truth_range_m;

    /// The DN plane of frequency `i`, tap `k`.
    std::span<const std::uint32_t> tap(std::size_t i, std::size_t k) const {
        return taps[i * calibration.tap_count() + k];
    }
};

/// The EXR channel name of frequency `i`, tap `k`: "tof.f<i>.tap<k>".
std::string tap_channel_name(std::size_t i, std::size_t k);

/// Reads the EXR at `exr_path` and its metadata (FRAME.json beside it, else the EXR header);
/// throws sim::IoError for an unreadable EXR or sidecar, sim::ConfigError for a malformed
/// sidecar or when there is no metadata at all.
FrameFile read_frame_file(const std::filesystem::path& exr_path);

/// The sidecar's sensor_type; throws sim::ConfigError naming /sensor_type when it is
/// missing or not a string.
std::string sensor_type(const FrameFile& file);

/// Validates the sidecar `metadata` (read from `file`, named in errors) and returns its
/// calibration; throws sim::ConfigError.
TofCalibration read_tof_calibration(const nlohmann::json& metadata, const std::string& file);

/// Builds a TofFrame from a frame file; the tap channels are moved out of it. Throws
/// sim::ConfigError when the metadata is invalid, a tap channel is missing, is not uint32,
/// or does not match the sidecar's frequency and tap counts.
TofFrame make_tof_frame(FrameFile file);

/// read_frame_file() then make_tof_frame().
TofFrame read_tof_frame(const std::filesystem::path& exr_path);

}  // namespace depthsim::estimators::tof
