// Masks for scoring (see score_masks.h).

#include "estimators/scoring/score_masks.h"

#include "estimators/scoring/npy_reader.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/grey_image.h"
#include "sim/png_io.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace depthsim::estimators::scoring {

namespace fs = std::filesystem;

namespace {

const sim::Channel* find_in(const ScoreMap& map, const std::string& name) {
    return map.frame ? map.frame->find(name) : nullptr;
}

std::vector<float> as_floats(const sim::Channel& c) {
    if (c.type() == sim::ChannelType::kFloat32) return std::get<std::vector<float>>(c.data);
    const auto& u = std::get<std::vector<std::uint32_t>>(c.data);
    return std::vector<float>(u.begin(), u.end());
}

std::vector<std::uint8_t> threshold(const std::vector<float>& v, float above) {
    std::vector<std::uint8_t> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] > above ? 1 : 0;
    return out;
}

// 8/16-bit mask images: the SDK's "== 255" rule (65535 for 16 bits), or 0/1 masks.
std::vector<std::uint8_t> integer_mask(const std::vector<float>& v, int bits) {
    const bool binary = std::all_of(v.begin(), v.end(), [](float x) { return x == 0 || x == 1; });
    const float in = binary ? 1.0f : (bits == 16 ? 65535.0f : 255.0f);
    std::vector<std::uint8_t> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] == in ? 1 : 0;
    return out;
}

void check_size(const std::string& file, int w, int h, int width, int height) {
    if (w != width || h != height) {
        throw sim::ConfigError(file, "",
                               fmt::format("mask is {} x {}, expected the ground truth's {} x {}",
                                           w, h, width, height));
    }
}

std::string extension_of(const std::string& file) {
    std::string ext = fs::path(file).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

[[noreturn]] void missing(const std::string& spec, const std::string& what, const ScoreMap& gt) {
    std::vector<std::string> names;
    if (gt.frame) {
        for (const sim::Channel& c : gt.frame->channels()) names.push_back(c.name);
    }
    throw sim::ConfigError(
        "--mask " + spec, "",
        gt.frame ? fmt::format("needs {} in the ground truth {}; it has: {}", what, gt.source,
                               fmt::join(names, ", "))
                 : fmt::format("needs {}, but the ground truth {} is not an EXR frame (give a "
                               "mask file instead)",
                               what, gt.source));
}

// saturated / low_signal: from the GT's mask channel, else the estimate's invalid_reason bit.
std::vector<std::uint8_t> reason_mask(const std::string& spec, const ScoreMap& gt,
                                      const ScoreMap& pred, std::uint32_t bit) {
    if (const sim::Channel* c = find_in(gt, "mask." + spec)) return threshold(as_floats(*c), 0.5f);
    const sim::Channel* reason = find_in(pred, "invalid_reason");
    if (reason == nullptr || reason->type() != sim::ChannelType::kUint32) {
        missing(spec,
                fmt::format("channel mask.{} (or a uint32 invalid_reason in the prediction)", spec),
                gt);
    }
    const auto& r = std::get<std::vector<std::uint32_t>>(reason->data);
    std::vector<std::uint8_t> out(r.size());
    for (std::size_t i = 0; i < r.size(); ++i) out[i] = (r[i] & bit) != 0 ? 1 : 0;
    return out;
}

}  // namespace

ScoreMask read_mask_file(const std::string& spec, int width, int height) {
    const MapSpec parsed = parse_map_spec(spec);
    const std::string ext = extension_of(parsed.file);
    ScoreMask mask;
    mask.name = fs::path(parsed.file).stem().string();
    if (ext == ".exr") {
        const sim::Frame frame = sim::read_exr(parsed.file);
        const sim::Channel* c = parsed.channel.empty()
                                    ? (frame.channels().empty() ? nullptr : &frame.channels()[0])
                                    : frame.find(parsed.channel);
        if (c == nullptr) {
            throw sim::ConfigError(parsed.file, "",
                                   fmt::format("no channel '{}' for the mask", parsed.channel));
        }
        check_size(parsed.file, frame.width(), frame.height(), width, height);
        mask.include = threshold(as_floats(*c), 0.5f);
        if (!parsed.channel.empty()) mask.name = parsed.channel;
    } else if (ext == ".npy") {
        const NpyArray a = read_npy(parsed.file);
        check_size(parsed.file, a.width, a.height, width, height);
        mask.include = threshold(a.values, 0.5f);
    } else {
        const sim::ImageF image = sim::grey_from_image(sim::read_image(parsed.file), parsed.file);
        check_size(parsed.file, image.width, image.height, width, height);
        mask.include = !image.is_float && image.bits <= 16 ? integer_mask(image.pixels, image.bits)
                                                           : threshold(image.pixels, 0.5f);
    }
    return mask;
}

ScoreMask make_mask(const std::string& spec, const ScoreMap& gt, const ScoreMap& pred,
                    const MaskOptions& options) {
    const std::string ext = extension_of(parse_map_spec(spec).file);
    const bool is_file = fs::exists(parse_map_spec(spec).file) || ext == ".png" || ext == ".exr" ||
                         ext == ".npy" || ext == ".pfm" || spec.find('/') != std::string::npos;
    if (is_file) return read_mask_file(spec, gt.width, gt.height);
    ScoreMask mask;
    mask.name = spec;
    if (spec == "mpi") {
        const sim::Channel* c = find_in(gt, "tof.direct_fraction");
        if (c == nullptr) missing(spec, "channel tof.direct_fraction", gt);
        const std::vector<float> f = as_floats(*c);
        mask.include.resize(f.size());
        // A pixel without return (NaN or no signal) is not multipath-affected: f < t is false.
        for (std::size_t i = 0; i < f.size(); ++i) {
            mask.include[i] = f[i] < options.mpi_direct_fraction ? 1 : 0;
        }
    } else if (spec == "saturated") {
        mask.include = reason_mask(spec, gt, pred, 2u);
    } else if (spec == "low_signal") {
        mask.include = reason_mask(spec, gt, pred, 1u);
    } else if (const sim::Channel* c = find_in(gt, "mask." + spec)) {
        mask.include = threshold(as_floats(*c), 0.5f);
    } else if (const sim::Channel* plain = find_in(gt, spec)) {
        mask.include = threshold(as_floats(*plain), 0.5f);
    } else {
        missing(spec, fmt::format("channel mask.{}", spec), gt);
    }
    DS_CHECK(mask.include.size() == static_cast<std::size_t>(gt.width) * gt.height,
             "mask {} has {} pixels", spec, mask.include.size());
    return mask;
}

}  // namespace depthsim::estimators::scoring
