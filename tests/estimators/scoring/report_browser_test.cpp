// Opens the HTML score report in a real headless browser (Debian's chromium, installed by
// tools/install_deps.sh) and checks what a person would see: a screenshot that shows the
// colour-mapped pictures, every <img> decoded at its size, every SVG plot laid out, and no
// console message. The page itself has no script; the test adds a probe script to a copy
// (allowing inline script in that copy's Content-Security-Policy) that logs each image's
// natural size and each SVG's box to the console, which chromium writes to stderr.
//
// The second test breaks one picture's data URI and adds a script error, and checks that the
// same checks catch both, so the first test can fail.

#include "estimators/scoring/report_html.h"
#include "sim/colormap.h"
#include "sim/png_io.h"
#include "tests/estimators/scoring/report_case.h"
#include "tests/support/test_support.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace depthsim::estimators::scoring {
namespace {

namespace fs = std::filesystem;
using depthsim::testing::ReportCase;
using depthsim::testing::ScratchDir;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;

// Logs, once everything has loaded, "depthsim-probe img ID W H" per image (natural size; 0 0
// if it did not decode), "depthsim-probe svg W H" per SVG (laid-out size) and "... done".
constexpr const char* kProbe = R"(<script>
window.addEventListener('load', () => {
  for (const i of document.images)
    console.log('depthsim-probe img ' + i.id + ' ' + i.naturalWidth + ' ' + i.naturalHeight);
  for (const s of document.querySelectorAll('svg')) {
    const r = s.getBoundingClientRect();
    console.log('depthsim-probe svg ' + Math.round(r.width) + ' ' + Math.round(r.height));
  }
  console.log('depthsim-probe done');
});
</script>
)";

// The report's policy with inline script allowed, for the probed copy only.
constexpr const char* kPolicy = "content=\"default-src 'none';";
constexpr const char* kProbedPolicy = "content=\"default-src 'none'; script-src 'unsafe-inline';";

struct BrowserRun {
    int exit_code = -1;
    std::string log;                                    // chromium's stderr
    std::vector<std::string> console;                   // console messages other than the probe's
    std::map<std::string, std::pair<int, int>> images;  // id -> natural size
    std::vector<std::pair<int, int>> svgs;              // laid-out sizes
    bool probe_done = false;
    bool has_screenshot = false;
    sim::ImageF screenshot;
};

std::string replace_once(std::string text, const std::string& what, const std::string& with) {
    const std::size_t at = text.find(what);
    if (at == std::string::npos) return text;
    return text.replace(at, what.size(), with);
}

void parse_console(BrowserRun& run) {
    // Chromium logs console messages as `...:INFO:CONSOLE(...)] "MESSAGE", source: URL (LINE)`.
    const std::regex console_line(R"re(:CONSOLE[^\]]*\] "(.*)", source: )re");
    std::istringstream lines(run.log);
    for (std::string line; std::getline(lines, line);) {
        std::smatch m;
        if (!std::regex_search(line, m, console_line)) continue;
        std::istringstream words(m[1].str());
        std::string tag, what;
        words >> tag >> what;
        if (tag != "depthsim-probe") {
            run.console.push_back(m[1].str());
        } else if (what == "img") {
            std::string id;
            int w = 0, h = 0;
            words >> id >> w >> h;
            run.images[id] = {w, h};
        } else if (what == "svg") {
            int w = 0, h = 0;
            words >> w >> h;
            run.svgs.emplace_back(w, h);
        } else if (what == "done") {
            run.probe_done = true;
        }
    }
}

// Runs chromium on a probed copy of `html` in `dir`; 1600 x 1100 CSS px at scale 1 shows the
// pictures row and the plots.
BrowserRun open_in_chromium(const std::string& html, const ScratchDir& dir) {
    std::string probed = replace_once(html, kPolicy, kProbedPolicy);
    probed = replace_once(probed, "</body>", std::string(kProbe) + "</body>");
    const fs::path page = dir.write("probed.html", probed);
    const fs::path shot = dir / "screenshot.png";
    const fs::path err = dir / "chromium.err";
    // No D-Bus here: the disabled address stops chromium from trying (and logging) it.
    const std::string command =
        "DBUS_SESSION_BUS_ADDRESS=disabled: timeout 60 chromium --headless --no-sandbox "
        "--disable-gpu --no-first-run --disable-extensions --disable-background-networking "
        "--disable-dev-shm-usage --hide-scrollbars --force-device-scale-factor=1 "
        "--force-color-profile=srgb --window-size=1600,1100 --virtual-time-budget=5000 "
        "--enable-logging=stderr --v=0 --user-data-dir='" +
        (dir / "profile").string() + "' --screenshot='" + shot.string() + "' 'file://" +
        page.string() + "' >/dev/null 2>'" + err.string() + "' </dev/null";
    const int status = std::system(command.c_str());
    BrowserRun run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.log = depthsim::testing::read_file(err);
    parse_console(run);
    if (fs::exists(shot)) {
        run.screenshot = sim::read_image(shot);
        run.has_screenshot = true;
    }
    return run;
}

using Rgb = std::array<int, 3>;

// How many screenshot pixels have exactly each colour (alpha, if any, ignored).
std::map<Rgb, int> colour_counts(const sim::ImageF& image) {
    std::map<Rgb, int> counts;
    const int c = image.channels;
    for (std::size_t p = 0; p + c <= image.pixels.size(); p += c) {
        ++counts[{static_cast<int>(image.pixels[p]), static_cast<int>(image.pixels[p + 1]),
                  static_cast<int>(image.pixels[p + 2])}];
    }
    return counts;
}

Rgb rgb(const std::array<std::uint8_t, 3>& c) { return {c[0], c[1], c[2]}; }

// Everything wrong with what chromium showed of the ReportCase report (empty: all good).
std::vector<std::string> report_problems(const BrowserRun& run) {
    std::vector<std::string> problems;
    if (run.exit_code != 0)
        problems.push_back("chromium exited with " + std::to_string(run.exit_code));
    for (const std::string& message : run.console) problems.push_back("console: " + message);
    if (!run.probe_done) problems.push_back("the probe did not run");
    const int w = ReportCase::kWidth, h = ReportCase::kHeight;
    for (const char* id : {"img-input", "img-pred", "img-gt", "img-error"}) {
        const auto it = run.images.find(id);
        if (it == run.images.end()) {
            problems.push_back(std::string(id) + ": no such image");
        } else if (it->second != std::pair<int, int>(w, h)) {
            problems.push_back(fmt::format("{}: decoded as {} x {}, expected {} x {}", id,
                                           it->second.first, it->second.second, w, h));
        }
    }
    // 3 colour bars, the histogram and error vs distance, each laid out with a size.
    int drawn = 0;
    for (const auto& [sw, sh] : run.svgs) drawn += sw > 0 && sh > 0;
    if (drawn != 5) problems.push_back(fmt::format("{} SVG plots drawn, expected 5", drawn));
    if (!run.has_screenshot) {
        problems.push_back("no screenshot");
        return problems;
    }
    const std::map<Rgb, int> counts = colour_counts(run.screenshot);
    // Pictures and gradients give hundreds of colours; a blank page has one, and black text on
    // white only its anti-aliasing greys.
    if (counts.size() < 200)
        problems.push_back(fmt::format("only {} colours on screen", counts.size()));
    // The error map's saturated ends: each band is 48 x 10 source pixels (a few without
    // estimate), shown magnified 6 x 6, so about 17000 screen pixels; the colour bar's gradient
    // end adds a few dozen. Half the band proves the picture itself is on screen.
    const int band_px = w * 10 * 36 / 2;
    const auto count_of = [&](const Rgb& c) {
        const auto it = counts.find(c);
        return it == counts.end() ? 0 : it->second;
    };
    for (const auto& [name, colour] :
         {std::pair<std::string, Rgb>{"blue (too near)", rgb(sim::diverging(-1.0))},
          {"red (too far)", rgb(sim::diverging(1.0))}}) {
        const int n = count_of(colour);
        if (n < band_px) {
            problems.push_back(
                fmt::format("error map {}: {} screen pixels, expected >= {}", name, n, band_px));
        }
    }
    // The ground truth's near (left, 1 m) column is the colour map's red end: 32 x 6 x 6 px.
    const int near_px = count_of(rgb(sim::turbo(1.0)));
    if (near_px < 32 * 36)
        problems.push_back(fmt::format("near colour: {} screen pixels", near_px));
    return problems;
}

// The shared assertion message: the problems and the end of chromium's log.
std::string explain(const std::vector<std::string>& problems, const BrowserRun& run) {
    std::string s;
    for (const std::string& p : problems) s += "  " + p + "\n";
    return s + "chromium log (last 2000 bytes):\n" +
           run.log.substr(run.log.size() > 2000 ? run.log.size() - 2000 : 0);
}

TEST(ReportBrowser, ChromiumShowsEveryPictureAndPlotWithoutConsoleErrors) {
    const ReportCase c;
    ScratchDir dir;
    const fs::path report = write_report(dir / "report", c.inputs);
    const BrowserRun run = open_in_chromium(depthsim::testing::read_file(report), dir);
    const std::vector<std::string> problems = report_problems(run);
    if (!problems.empty()) {
        // Keep what chromium saw for a person to look at (the scratch directory goes away).
        const fs::path keep = fs::temp_directory_path() / "depthsim-report-browser-failure";
        fs::create_directories(keep);
        for (const char* name : {"probed.html", "screenshot.png", "chromium.err"}) {
            std::error_code ignored;
            fs::copy_file(dir / name, keep / name, fs::copy_options::overwrite_existing, ignored);
        }
        ADD_FAILURE() << "the page, screenshot and log are kept in " << keep.string();
    }
    EXPECT_TRUE(problems.empty()) << explain(problems, run);
}

TEST(ReportBrowser, ABrokenPictureAndAScriptErrorAreCaught) {
    const ReportCase c;
    ScratchDir dir;
    std::string html = render_report_html(c.inputs);
    // Cut the error map's PNG after 60 base64 characters (its header survives, its data not).
    const std::string marker = "id=\"img-error\"";
    const std::size_t img = html.find(marker);
    ASSERT_NE(img, std::string::npos);
    const std::size_t data = html.find("base64,", img) + 7;
    const std::size_t end = html.find('"', data);
    html.replace(data + 60, end - (data + 60), "AAAA");
    html = replace_once(html, "</body>", "<script>depthsim_no_such_function();</script></body>");
    const BrowserRun run = open_in_chromium(html, dir);
    const std::vector<std::string> problems = report_problems(run);
    EXPECT_THAT(problems, Contains(HasSubstr("img-error: decoded as 0 x 0")))
        << explain(problems, run);
    EXPECT_THAT(problems, Contains(HasSubstr("console: Uncaught ReferenceError")))
        << explain(problems, run);
    EXPECT_THAT(problems, Contains(HasSubstr("error map blue"))) << explain(problems, run);
    // The other pictures still decode: the checks single out what is broken.
    EXPECT_THAT(problems, Not(Contains(HasSubstr("img-gt")))) << explain(problems, run);
}

}  // namespace
}  // namespace depthsim::estimators::scoring
