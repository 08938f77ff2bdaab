#include "sensors/stereo/middlebury_export.h"

#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/pfm_io.h"
#include "sim/png_io.h"
#include "sim/preview.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <system_error>

namespace depthsim::sensors {

namespace fs = std::filesystem;

namespace {

std::string matrix_text(const sim::Intrinsics& k) {
    return fmt::format("[{} {} {}; 0 {} {}; 0 0 1]", k.fx, k.skew, k.cx, k.fy, k.cy);
}

std::vector<std::uint8_t> raw_grey(const sim::Frame& frame, double adc_max_dn) {
    const auto raw = frame.uints("raw");
    std::vector<std::uint8_t> out(raw.size());
    for (std::size_t i = 0; i < raw.size(); ++i) {
        out[i] = static_cast<std::uint8_t>(
            std::lround(std::clamp(255.0 * raw[i] / adc_max_dn, 0.0, 255.0)));
    }
    return out;
}

double luminance_reference(const sim::Frame& frame) {
    const auto r = frame.floats("R"), g = frame.floats("G"), b = frame.floats("B");
    std::vector<float> y;
    for (std::size_t i = 0; i < r.size(); ++i) {
        const double l = 0.2126 * r[i] + 0.7152 * g[i] + 0.0722 * b[i];
        if (std::isfinite(l)) y.push_back(static_cast<float>(l));
    }
    double reference = sim::percentile(y, 0.99);
    if (!(reference > 0.0) && !y.empty()) reference = *std::max_element(y.begin(), y.end());
    return reference;
}

std::vector<std::uint8_t> radiance_rgb(const sim::Frame& frame, double reference) {
    const auto r = frame.floats("R"), g = frame.floats("G"), b = frame.floats("B");
    std::vector<std::uint8_t> out(3 * r.size(), 0);
    if (!(reference > 0.0)) return out;
    const double scale = 0.8 / reference;
    for (std::size_t i = 0; i < r.size(); ++i) {
        out[3 * i] = sim::srgb_encode8(scale * r[i]);
        out[3 * i + 1] = sim::srgb_encode8(scale * g[i]);
        out[3 * i + 2] = sim::srgb_encode8(scale * b[i]);
    }
    return out;
}

std::vector<std::uint8_t> nocc_png(const sim::Frame& frame) {
    const auto d = frame.floats("disparity");
    const auto nonocc = frame.floats("mask.nonocc");
    std::vector<std::uint8_t> out(d.size());
    for (std::size_t i = 0; i < d.size(); ++i) {
        out[i] = !std::isfinite(d[i]) ? 0 : nonocc[i] > 0.5f ? 255 : 128;
    }
    return out;
}

void write_image(const fs::path& path, const sim::Frame& frame, const MiddleburyPair& pair,
                 double reference) {
    if (pair.image == MiddleburyImage::kRaw) {
        sim::write_png(path, frame.width(), frame.height(), 1, raw_grey(frame, pair.adc_max_dn));
    } else {
        sim::write_png(path, frame.width(), frame.height(), 3, radiance_rgb(frame, reference));
    }
}

fs::path temporary_sibling(const fs::path& dir) {
    static std::atomic<std::uint64_t> counter{0};
    return dir.parent_path() /
           fmt::format(".{}.tmp-{}-{}", dir.filename().string(), ::getpid(), counter.fetch_add(1));
}

// Writes every file into `tmp`; the caller renames it.
void write_all(const fs::path& tmp, const MiddleburyPair& pair) {
    const sim::Frame& l = *pair.left;
    const sim::Frame& r = *pair.right;
    const double reference =
        pair.image == MiddleburyImage::kRadiance ? luminance_reference(l) : 0.0;
    write_image(tmp / "im0.png", l, pair, reference);
    write_image(tmp / "im1.png", r, pair, reference);
    sim::write_pfm(tmp / "disp0GT.pfm", l.width(), l.height(), 1, l.floats("disparity"));
    sim::write_pfm(tmp / "disp1GT.pfm", r.width(), r.height(), 1, r.floats("disparity"));
    sim::write_png(tmp / "mask0nocc.png", l.width(), l.height(), 1, nocc_png(l));
    sim::write_png(tmp / "mask1nocc.png", r.width(), r.height(), 1, nocc_png(r));
    const std::string calib =
        middlebury_calib(pair.cam0, pair.cam1, pair.baseline_m, l.width(), l.height(),
                         l.floats("disparity"), r.floats("disparity"));
    sim::write_file_atomic(tmp / "calib.txt", calib);
}

}  // namespace

std::string middlebury_calib(const sim::Intrinsics& cam0, const sim::Intrinsics& cam1,
                             double baseline_m, int width, int height, std::span<const float> disp0,
                             std::span<const float> disp1) {
    double lo = sim::kInf, hi = -sim::kInf;
    for (auto disp : {disp0, disp1}) {
        for (float d : disp) {
            if (!std::isfinite(d)) continue;
            lo = std::min(lo, static_cast<double>(d));
            hi = std::max(hi, static_cast<double>(d));
        }
    }
    if (!(lo <= hi)) lo = hi = 0.0;  // no surface at all
    const auto vmin = static_cast<long long>(std::floor(lo));
    const auto vmax = static_cast<long long>(std::ceil(hi));
    const long long ndisp = std::max(1LL, vmax + 1);
    return fmt::format(
        "cam0={}\ncam1={}\ndoffs={}\nbaseline={}\nwidth={}\nheight={}\nndisp={}\nisint=0\n"
        "vmin={}\nvmax={}\ndyavg=0\ndymax=0\n",
        matrix_text(cam0), matrix_text(cam1), cam1.cx - cam0.cx, baseline_m * 1000.0, width, height,
        ndisp, vmin, vmax);
}

std::vector<fs::path> write_middlebury(const fs::path& dir, const MiddleburyPair& pair) {
    DS_CHECK(pair.left != nullptr && pair.right != nullptr, "pair");
    const fs::path tmp = temporary_sibling(dir);
    std::error_code ec;
    fs::create_directories(tmp, ec);
    if (ec)
        throw sim::OutputError(
            fmt::format("{}: cannot create folder: {}", tmp.string(), ec.message()));
    try {
        write_all(tmp, pair);
        fs::remove_all(dir, ec);  // replace an earlier export of this frame
        fs::rename(tmp, dir, ec);
        if (ec) {
            throw sim::OutputError(fmt::format("{}: cannot write: {}", dir.string(), ec.message()));
        }
    } catch (...) {
        fs::remove_all(tmp, ec);
        throw;
    }
    std::vector<fs::path> out;
    for (const char* name : {"im0.png", "im1.png", "disp0GT.pfm", "disp1GT.pfm", "mask0nocc.png",
                             "mask1nocc.png", "calib.txt"}) {
        out.push_back(dir / name);
    }
    return out;
}

}  // namespace depthsim::sensors
