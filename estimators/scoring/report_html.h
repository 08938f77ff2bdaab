#pragma once
// The self-contained HTML score report: one file, report.html, that opens offline in any
// browser. It shows the input image (if given), the prediction, the ground truth and the
// signed error map side by side, each with its colour bar and value range; the error
// histogram; error vs distance; the metrics table (one column per mask); and the sources and
// the command's settings. Pictures are PNG data: URIs and plots inline SVG, all drawn by
// depthsim; the page has no script, and its Content-Security-Policy forbids every fetch, so
// it never touches the network. All text from inputs is escaped.

#include "estimators/scoring/score.h"
#include "estimators/scoring/score_map.h"
#include "sim/atomic_file.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace depthsim::estimators::scoring {

/// What a report shows. pred, gt and result must be set; pred, gt and result->signed_error
/// must have the same size.
struct ReportInputs {
    std::string title;  // e.g. "sgm on stereo_textured/left/000000"
    MapKind kind = MapKind::kDepth;
    const ScoreMap* pred = nullptr;       // required
    const ScoreMap* gt = nullptr;         // required
    const ScoreResult* result = nullptr;  // required: metrics table, signed error
    /// Optional input image (e.g. the left view), grey (1) or RGB (3) channels interleaved,
    /// top row first; linear values in [0, 1] expected (clipped), shown sRGB-encoded.
    int image_width = 0, image_height = 0, image_channels = 0;
    std::vector<float> image;
    std::string image_source;  // where the input image came from, shown if set
    /// The command's settings (option -> value), shown in the settings table; null for none.
    nlohmann::json settings;
};

/// The report page as a string (UTF-8 HTML5). Throws sim::InternalError if a required input
/// is missing or the sizes disagree, sim::IoError if a PNG cannot be encoded.
std::string render_report_html(const ReportInputs& in);

/// Writes DIR/report.html (render_report_html) atomically (sim::write_file_atomic), creating
/// DIR; returns the path. Throws sim::IoError naming the file if it cannot be written.
std::filesystem::path write_report(const std::filesystem::path& dir, const ReportInputs& in);

/// DIR/report.html written to its temporary but not committed, for a caller that writes it
/// all or none with other files (sim::commit_all); creates DIR. Throws as write_report.
std::unique_ptr<sim::AtomicFile> stage_report(const std::filesystem::path& dir,
                                              const ReportInputs& in);

}  // namespace depthsim::estimators::scoring
