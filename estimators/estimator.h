#pragma once
// The estimator interface. An estimator turns the files a sensor writes (raw channels and
// sidecars: what a real sensor could have produced) into maps: depth, range, disparity or
// flow, with validity, confidence and statistics. It is built once from a parameter block
// (a JSON object: a suite's "options", or the command line's flags) in which unknown keys
// are refused; estimate() is const and may run on many threads.
//
// Every estimator has one line in the registry (estimators/registry.cpp), pointing at its
// EstimatorInfo: name, description, inputs, parameters and factory. `depthsim estimate`,
// the leaderboard and every later pipeline reach estimators through that table only, so
// adding one means its own files, that line and its tests (docs/architecture.md).

#include "estimators/map_kind.h"
#include "sim/frame.h"
#include "sim/params.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace depthsim::estimators {

/// One input of an estimator: a file, or several, it reads.
struct InputSpec {
    /// The input's name: the CLI flag is --<name>, a suite may name rig views under it.
    std::string_view name;
    std::string_view help;             ///< one line for --help and --list
    std::string_view short_flag = {};  ///< "l" gives -l as well; empty for none
    bool required = true;
    bool many = false;  ///< several files (--views A B C)
    /// In a suite (a rendered sensor's folder): the rig view it is by default
    /// (<sensor>/<view>/<frame>.exr), or empty for the sensor's own frame
    /// (<sensor>/<frame>.exr). Suites give other views under the input's name.
    std::string_view view = {};
    /// In a suite: file-name suffixes tried in order before the frame itself, the first
    /// that exists is the input ("_histogram": <frame>_histogram.exr).
    std::vector<std::string_view> prefer_suffixes = {};
    /// Suites never give this input (a calibration file for captures, say).
    bool suites_omit = false;
    std::size_t min_files = 1;  ///< with `many`: the fewest files it takes
};

/// The value type of a parameter, as the parameter block holds it.
enum class ParamType {
    kNumber,    ///< a finite number
    kInteger,   ///< an integer
    kBoolean,   ///< true or false; on the CLI a flag (negated: --no-x sets false)
    kString,    ///< a string, one of `choices` when there are any
    kSize,      ///< [W, H]; on the CLI "WxH"
    kVec3List,  ///< [[x, y, z], ...]; on the CLI a repeated "X,Y,Z"
};

/// One key of an estimator's parameter block: what --help, --list and docs/ show. The
/// estimator's factory reads and validates the block itself (sim::Params), and a test
/// checks that the keys it reads are the ones listed here.
struct ParamSpec {
    std::string_view key;  ///< in the block ("max_disp")
    ParamType type;
    std::string_view help;          ///< one line, with the unit
    std::string_view default_text;  ///< for --help and docs; empty when required or derived
    std::string_view flag = {};     ///< the CLI flag; default "--" + key with '-' for '_'
    bool negated = false;           ///< kBoolean: the flag sets false ("--no-lr-check")
    bool required = false;
    std::vector<std::string_view> choices = {};  ///< kString: the values allowed
};

/// The CLI flag of `spec`: spec.flag, else "--" + key with '-' for '_'.
std::string flag_of(const ParamSpec& spec);

/// The files of one estimate, by input name.
struct EstimateInputs {
    std::map<std::string, std::vector<std::filesystem::path>> files;

    bool has(std::string_view name) const;
    /// The one file of input `name`; throws sim::InternalError when there is not exactly one.
    const std::filesystem::path& file(std::string_view name) const;
    /// Every file of input `name` (empty when none).
    const std::vector<std::filesystem::path>& all(std::string_view name) const;
};

/// What an estimator returns: its maps as the channels of a frame whose metadata is the
/// estimate's sidecar, and which channel is what.
struct Estimate {
    sim::Frame maps;
    MapKind kind = MapKind::kDepth;  ///< what `map_channel` holds
    std::string map_channel;         ///< "disparity", "range", "Z"
    std::string valid_channel;       ///< uint32 1 = valid; empty when there is none
    std::string confidence_channel;  ///< float32 in [0, 1]; empty when there is none
    /// The input the maps are of (their pixel grid): a left view, a frame, the reference
    /// view; default outputs and truth checks go beside it.
    std::filesystem::path reference;
    /// The estimation's own run time, s, reading the files excluded. Never in the sidecar
    /// (it varies from run to run).
    double seconds = 0.0;

    /// The sidecar's "statistics" (valid_pixels, ...), an empty object when there are none.
    nlohmann::json statistics() const;
    /// statistics()["valid_pixels"], 0 when absent.
    std::size_t valid_pixels() const;
};

/// An estimate compared with ground truth found in its input files (rendered frames carry
/// it; captures do not). Scoring, not estimation: it runs after estimate(), on the files.
struct TruthCheck {
    nlohmann::json sidecar;  ///< the sidecar's "error_vs_ground_truth" block
    /// One line after "vs ": "ground-truth range: median |error| 1.2 mm, ...".
    std::string summary;
};

class Estimator {
  public:
    virtual ~Estimator() = default;
    /// The registry name ("sgm").
    virtual std::string_view name() const = 0;
    /// The input the estimate will be of (see Estimate::reference), before reading any
    /// file: default outputs are named after it. Throws sim::ConfigError at the parameter
    /// that picks it when it does not fit `inputs`.
    virtual std::filesystem::path reference(const EstimateInputs& inputs) const = 0;
    /// Checks the parameters against an image size known in advance (a suite's sensor),
    /// throwing sim::ConfigError at the parameter; estimate() checks the same.
    virtual void check_image_size(int /*width*/, int /*height*/) const {}
    /// Reads `inputs` and estimates; never reads ground truth. Throws sim::ConfigError or
    /// sim::IoError naming a file for bad input, sim::ConfigError at a parameter that does
    /// not fit the input. Deterministic: the same bits on any number of threads.
    virtual Estimate estimate(const EstimateInputs& inputs) const = 0;
    /// The options as resolved (defaults filled in), as a leaderboard records them.
    virtual nlohmann::json options() const = 0;
};

/// Builds an estimator from its parameter block; throws sim::ConfigError at the key.
using EstimatorFactory = std::unique_ptr<Estimator> (*)(const sim::Params& block);
/// Compares an estimate with the ground truth in its inputs, or nullopt when they hold none.
using TruthChecker = std::optional<TruthCheck> (*)(const EstimateInputs& inputs,
                                                   const Estimate& estimate);

/// Everything the registry knows of one estimator.
struct EstimatorInfo {
    std::string_view name;         ///< "sgm", "plane_sweep"; the CLI writes '-' for '_'
    std::string_view description;  ///< one line
    std::vector<InputSpec> inputs;
    std::vector<ParamSpec> params;
    /// Sensor types whose frames it runs on in a suite ("stereo"); the first names the
    /// frames in messages.
    std::vector<std::string_view> sensor_types;
    /// The kinds it can be scored as: its own (first), and those its map converts to.
    std::vector<MapKind> kinds;
    /// Default output beside the reference input: <stem><suffix> ("_disparity.pfm").
    std::string_view output_suffix;
    EstimatorFactory make;
    TruthChecker check_truth = nullptr;
};

}  // namespace depthsim::estimators
