#pragma once
// A small constructed score for the report tests: a 48 x 32 depth ramp from 1 m (left) to
// 3 m (right) with an unknown (+inf) corner, a prediction that is 0.3 m too far in the top
// band, 0.3 m too near in the bottom band and 0.05 m too far between, with a few "no estimate"
// (NaN) pixels, an input image, and a score JSON written by hand (values from the data).
//
// Header-only, used by tests/estimators/scoring/report_*_test.cpp.

#include "estimators/scoring/report_html.h"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace depthsim::testing {

struct ReportCase {
    static constexpr int kWidth = 48;
    static constexpr int kHeight = 32;
    static constexpr float kBandError_m = 0.3f;  // top band +, bottom band -
    estimators::scoring::ScoreMap pred, gt;
    estimators::scoring::ScoreResult result;
    estimators::scoring::ReportInputs inputs;

    ReportCase() {
        const float inf = std::numeric_limits<float>::infinity();
        const float nan = std::numeric_limits<float>::quiet_NaN();
        const std::size_t n = static_cast<std::size_t>(kWidth) * kHeight;
        for (estimators::scoring::ScoreMap* map : {&gt, &pred}) {
            map->width = kWidth;
            map->height = kHeight;
            map->values.assign(n, 0.0f);
        }
        gt.source = "gt/000000.exr:depth";
        pred.source = "pred/000000.pfm";
        result.signed_error.assign(n, nan);
        std::vector<float> image(n);
        double sum_abs = 0.0, sum = 0.0;
        int valid = 0, known = 0;
        for (int y = 0; y < kHeight; ++y) {
            for (int x = 0; x < kWidth; ++x) {
                const std::size_t i = static_cast<std::size_t>(y) * kWidth + x;
                gt.values[i] = (x >= 40 && y < 6) ? inf : 1.0f + 2.0f * x / (kWidth - 1.0f);
                const float error = y < 10 ? kBandError_m : y >= 22 ? -kBandError_m : 0.05f;
                pred.values[i] = (x % 11 == 3 && y % 7 == 2) ? nan : gt.values[i] + error;
                image[i] = ((x / 6 + y / 6) % 2) ? 0.8f : 0.1f;
                if (!std::isfinite(gt.values[i])) continue;
                ++known;
                if (!std::isfinite(pred.values[i])) continue;
                result.signed_error[i] = pred.values[i] - gt.values[i];
                sum_abs += std::abs(result.signed_error[i]);
                sum += result.signed_error[i];
                ++valid;
            }
        }
        nlohmann::json all = {{"pixels", known},
                              {"mae_m", sum_abs / valid},
                              {"bias_m", sum / valid},
                              {"completeness", static_cast<double>(valid) / known},
                              {"abs_rel", nullptr}};
        result.json = {{"kind", "depth"},
                       {"pixels", known},
                       {"masks", {{"all", all}, {"nonocc", all}}},
                       {"error_vs_distance",
                        {{{"from_m", 1.0},
                          {"to_m", 2.0},
                          {"pixels", 100},
                          {"mae", 0.2},
                          {"bias", 0.01},
                          {"rmse", 0.25}},
                         {{"from_m", 2.0},
                          {"to_m", 3.0},
                          {"pixels", 90},
                          {"mae", 0.21},
                          {"bias", -0.02},
                          {"rmse", 0.26}}}}};
        inputs.title = "test estimator on constructed/000000";
        inputs.kind = estimators::scoring::MapKind::kDepth;
        inputs.pred = &pred;
        inputs.gt = &gt;
        inputs.result = &result;
        inputs.image_width = kWidth;
        inputs.image_height = kHeight;
        inputs.image_channels = 1;
        inputs.image = image;
        inputs.image_source = "left/000000.png";
        inputs.settings = {{"pred", pred.source}, {"gt", gt.source}, {"border", 0}};
    }
    ReportCase(const ReportCase&) = delete;  // inputs points into this object
    ReportCase& operator=(const ReportCase&) = delete;
};

/// A base64 decoder written independently of the encoder under test: a lookup table from
/// RFC 4648's alphabet, four characters to three bytes, stopping at padding. False on a bad
/// character or length.
inline bool base64_decode(const std::string& text, std::vector<std::uint8_t>& out) {
    const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::array<int, 256> value;
    value.fill(-1);
    for (std::size_t i = 0; i < alphabet.size(); ++i)
        value[static_cast<unsigned char>(alphabet[i])] = static_cast<int>(i);
    if (text.size() % 4 != 0) return false;
    out.clear();
    for (std::size_t i = 0; i < text.size(); i += 4) {
        int quad[4];
        int used = 4;
        for (int k = 0; k < 4; ++k) {
            const char c = text[i + k];
            if (c == '=') {
                used = std::min(used, k);
                quad[k] = 0;
            } else {
                quad[k] = value[static_cast<unsigned char>(c)];
                if (quad[k] < 0 || used < 4) return false;  // a character after padding
            }
        }
        out.push_back(static_cast<std::uint8_t>(quad[0] * 4 + quad[1] / 16));
        if (used > 2) out.push_back(static_cast<std::uint8_t>((quad[1] % 16) * 16 + quad[2] / 4));
        if (used > 3) out.push_back(static_cast<std::uint8_t>((quad[2] % 4) * 64 + quad[3]));
    }
    return true;
}

/// The pixels of a "data:image/png;base64,..." URI decoded by OpenCV (BGR order), or an
/// empty Mat if it is not one.
inline cv::Mat decode_png_data_uri(const std::string& uri) {
    const std::string prefix = "data:image/png;base64,";
    std::vector<std::uint8_t> png;
    if (uri.compare(0, prefix.size(), prefix) != 0 ||
        !base64_decode(uri.substr(prefix.size()), png))
        return {};
    return cv::imdecode(png, cv::IMREAD_UNCHANGED);
}

}  // namespace depthsim::testing
