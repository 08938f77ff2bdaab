#include "sensors/structured_light/patterns.h"

#include "sim/error.h"
#include "sim/png_io.h"
#include "sim/rng.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

namespace depthsim::sensors {

namespace {

using sim::Params;
using sim::Range;

// Keeps the dot draws apart from every other use of the fixed-pattern stream.
constexpr std::uint32_t kDotsSample = 0x444f5453;  // "DOTS"

template <class... Ts>
struct Overloaded : Ts... {
    using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

const char* axes_name(PatternAxes axes) {
    switch (axes) {
        case PatternAxes::kColumns:
            return "columns";
        case PatternAxes::kRows:
            return "rows";
        case PatternAxes::kBoth:
            return "both";
    }
    return "both";
}

bool has_columns(PatternAxes axes) { return axes != PatternAxes::kRows; }
bool has_rows(PatternAxes axes) { return axes != PatternAxes::kColumns; }

PatternAxes read_axes(const Params& block, std::string_view fallback) {
    const std::string axes = block.choice("axes", {"columns", "rows", "both"}, fallback);
    if (axes == "columns") return PatternAxes::kColumns;
    if (axes == "rows") return PatternAxes::kRows;
    return PatternAxes::kBoth;
}

std::vector<double> read_periods(const Params& block) {
    if (!block.has("periods_px")) {
        block.record("periods_px", nlohmann::json::array({16.0}));
        return {16.0};
    }
    const nlohmann::json& value = block.raw("periods_px");
    const std::string expectation = "must be a non-empty array of numbers > 0";
    if (!value.is_array() || value.empty()) block.fail_value("periods_px", expectation);
    std::vector<double> periods;
    for (const nlohmann::json& p : value) {
        if (!p.is_number() || !Range::positive().contains(p.get<double>())) {
            block.fail_value("periods_px", expectation);
        }
        periods.push_back(p.get<double>());
    }
    return periods;
}

std::vector<float> load_image(const Params& block, const std::string& relative, int width,
                              int height) {
    const std::filesystem::path path = std::filesystem::path(block.file()).parent_path() / relative;
    sim::ImageF image;
    try {
        image = sim::read_image(path);
    } catch (const sim::IoError& e) {
        block.fail("path", fmt::format("cannot read \"{}\": {}", relative, e.what()));
    }
    if (image.width != width || image.height != height) {
        block.fail("path", fmt::format("\"{}\" is {}x{}, the projector is {}x{}", relative,
                                       image.width, image.height, width, height));
    }
    // Integer images hold their stored values (0..255, 0..65535); floats are as given.
    const double scale = image.bits == 8 ? 1.0 / 255.0 : image.bits == 16 ? 1.0 / 65535.0 : 1.0;
    std::vector<float> values(static_cast<std::size_t>(width) * height);
    for (std::size_t i = 0; i < values.size(); ++i) {
        values[i] =
            static_cast<float>(std::clamp(image.pixels[i * image.channels] * scale, 0.0, 1.0));
    }
    return values;
}

PatternSequence read_sequence(const Params& block, int width, int height, PatternImages images) {
    const std::string type =
        block.choice("type", {"gray_code", "phase_shift", "dots", "image", "uniform"});
    PatternSequence sequence;
    if (type == "gray_code") {
        GrayCodeSequence s;
        s.axes = read_axes(block, "both");
        s.inverted = block.boolean("inverted", true);
        s.white_black = block.boolean("white_black", true);
        sequence = s;
    } else if (type == "phase_shift") {
        PhaseShiftSequence s;
        s.steps = static_cast<int>(block.integer("steps", 4, 3, 256));
        s.periods_px = read_periods(block);
        s.axes = read_axes(block, "columns");
        sequence = s;
    } else if (type == "dots") {
        DotsSequence s;
        s.density = block.number("density", 0.1, Range{0.0, 1.0, true, false});
        s.radius_px = block.number("radius_px", 1.0, Range::positive());
        s.seed = static_cast<std::uint64_t>(
            block.integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
        sequence = s;
    } else if (type == "image") {
        ImageSequence s;
        s.path = block.string("path");
        if (images == PatternImages::kLoad) s.values = load_image(block, s.path, width, height);
        sequence = s;
    } else {
        sequence = UniformSequence{block.number("value", 1.0, Range::closed(0.0, 1.0))};
    }
    block.finish();
    return sequence;
}

std::vector<PatternSequence> read_sequences(const std::vector<Params>& blocks, int width,
                                            int height, PatternImages images) {
    std::vector<PatternSequence> sequences;
    for (const Params& block : blocks) {
        sequences.push_back(read_sequence(block, width, height, images));
    }
    return sequences;
}

void add_gray_names(const GrayCodeSequence& s, int width, int height,
                    std::vector<std::string>& names) {
    if (s.white_black) {
        names.emplace_back("white");
        names.emplace_back("black");
    }
    const auto add_axis = [&](const char* axis, int bits) {
        for (int b = 0; b < bits; ++b) {
            names.push_back(fmt::format("gray.{}.{}", axis, b));
            if (s.inverted) names.push_back(fmt::format("gray.{}.{}.inv", axis, b));
        }
    };
    if (has_columns(s.axes)) add_axis("col", gray_bit_count(width));
    if (has_rows(s.axes)) add_axis("row", gray_bit_count(height));
}

void add_phase_names(const PhaseShiftSequence& s, std::vector<std::string>& names) {
    const auto add_axis = [&](const char* axis) {
        for (double period : s.periods_px) {
            for (int n = 0; n < s.steps; ++n) {
                names.push_back(fmt::format("phase.{}.p{:g}.s{}", axis, period, n));
            }
        }
    };
    if (has_columns(s.axes)) add_axis("col");
    if (has_rows(s.axes)) add_axis("row");
}

std::vector<std::string> stack_names(const std::vector<PatternSequence>& sequences, int width,
                                     int height) {
    std::vector<std::string> names;
    int image_count = 0;
    for (const PatternSequence& sequence : sequences) {
        std::visit(Overloaded{
                       [&](const GrayCodeSequence& s) { add_gray_names(s, width, height, names); },
                       [&](const PhaseShiftSequence& s) { add_phase_names(s, names); },
                       [&](const DotsSequence&) { names.emplace_back("dots"); },
                       [&](const ImageSequence&) {
                           names.push_back(fmt::format("image.{}", image_count++));
                       },
                       [&](const UniformSequence&) { names.emplace_back("uniform"); },
                   },
                   sequence);
    }
    return names;
}

struct Renderer {
    int width;
    int height;
    std::vector<PatternImage>& out;

    std::size_t pixels() const { return static_cast<std::size_t>(width) * height; }

    void constant(const char* name, float value) const {
        out.push_back({name, std::vector<float>(pixels(), value)});
    }

    // One image per (bit, inverse) along an axis: value = bit b of gray(index).
    void gray_axis(const GrayCodeSequence& s, bool columns) const {
        const int bits = gray_bit_count(columns ? width : height);
        for (int b = 0; b < bits; ++b) {
            const int shift = bits - 1 - b;
            PatternImage image{fmt::format("gray.{}.{}", columns ? "col" : "row", b),
                               std::vector<float>(pixels())};
            for (int j = 0; j < height; ++j) {
                for (int i = 0; i < width; ++i) {
                    const auto index = static_cast<std::uint32_t>(columns ? i : j);
                    image.values[static_cast<std::size_t>(j) * width + i] =
                        static_cast<float>((gray_encode(index) >> shift) & 1u);
                }
            }
            if (s.inverted) {
                PatternImage inverse{image.name + ".inv", image.values};
                for (float& v : inverse.values) v = 1.0f - v;
                out.push_back(std::move(image));
                out.push_back(std::move(inverse));
            } else {
                out.push_back(std::move(image));
            }
        }
    }

    void gray(const GrayCodeSequence& s) const {
        if (s.white_black) {
            constant("white", 1.0f);
            constant("black", 0.0f);
        }
        if (has_columns(s.axes)) gray_axis(s, true);
        if (has_rows(s.axes)) gray_axis(s, false);
    }

    void phase_axis(const PhaseShiftSequence& s, bool columns) const {
        for (double period : s.periods_px) {
            for (int n = 0; n < s.steps; ++n) {
                PatternImage image{
                    fmt::format("phase.{}.p{:g}.s{}", columns ? "col" : "row", period, n),
                    std::vector<float>(pixels())};
                const double shift = 2.0 * sim::kPi * n / s.steps;
                for (int j = 0; j < height; ++j) {
                    for (int i = 0; i < width; ++i) {
                        const double x = columns ? i : j;
                        image.values[static_cast<std::size_t>(j) * width + i] = static_cast<float>(
                            0.5 + 0.5 * std::cos(2.0 * sim::kPi * x / period - shift));
                    }
                }
                out.push_back(std::move(image));
            }
        }
    }

    void phase(const PhaseShiftSequence& s) const {
        if (has_columns(s.axes)) phase_axis(s, true);
        if (has_rows(s.axes)) phase_axis(s, false);
    }

    // Discs with a linear edge one pixel wide: 1 inside r - 0.5, 0 beyond r + 0.5.
    void dots(const DotsSequence& s) const {
        PatternImage image{"dots", std::vector<float>(pixels(), 0.0f)};
        const double reach = s.radius_px + 0.5;
        for (const sim::Vec2d& c : dot_centres(s, width, height)) {
            const int i0 = std::max(0, static_cast<int>(std::floor(c.x() - reach)));
            const int i1 = std::min(width - 1, static_cast<int>(std::ceil(c.x() + reach)));
            const int j0 = std::max(0, static_cast<int>(std::floor(c.y() - reach)));
            const int j1 = std::min(height - 1, static_cast<int>(std::ceil(c.y() + reach)));
            for (int j = j0; j <= j1; ++j) {
                for (int i = i0; i <= i1; ++i) {
                    const double d = std::hypot(i - c.x(), j - c.y());
                    const auto v = static_cast<float>(std::clamp(reach - d, 0.0, 1.0));
                    float& pixel = image.values[static_cast<std::size_t>(j) * width + i];
                    pixel = std::max(pixel, v);
                }
            }
        }
        out.push_back(std::move(image));
    }

    void image(const ImageSequence& s, int k) const {
        if (s.values.size() != pixels()) {
            throw sim::Error(
                fmt::format("pattern image \"{}\" is {} (not loaded or not {}x{} pixels)", s.path,
                            s.values.empty() ? "empty" : "of another size", width, height));
        }
        out.push_back({fmt::format("image.{}", k), s.values});
    }
};

nlohmann::json sequence_json(const PatternSequence& sequence) {
    return std::visit(Overloaded{
                          [](const GrayCodeSequence& s) -> nlohmann::json {
                              return {{"type", "gray_code"},
                                      {"axes", axes_name(s.axes)},
                                      {"inverted", s.inverted},
                                      {"white_black", s.white_black}};
                          },
                          [](const PhaseShiftSequence& s) -> nlohmann::json {
                              return {{"type", "phase_shift"},
                                      {"steps", s.steps},
                                      {"periods_px", s.periods_px},
                                      {"axes", axes_name(s.axes)}};
                          },
                          [](const DotsSequence& s) -> nlohmann::json {
                              return {{"type", "dots"},
                                      {"density", s.density},
                                      {"radius_px", s.radius_px},
                                      {"seed", s.seed}};
                          },
                          [](const ImageSequence& s) -> nlohmann::json {
                              return {{"type", "image"}, {"path", s.path}};
                          },
                          [](const UniformSequence& s) -> nlohmann::json {
                              return {{"type", "uniform"}, {"value", s.value}};
                          },
                      },
                      sequence);
}

}  // namespace

int gray_bit_count(int count) {
    DS_CHECK(count >= 1, "count = {}", count);
    int bits = 0;
    while ((std::int64_t{1} << bits) < count) ++bits;
    return bits;
}

PatternStack::PatternStack(std::vector<PatternSequence> sequences, int width, int height)
    : m_sequences(std::move(sequences)), m_width(width), m_height(height) {
    DS_CHECK(width >= 1 && height >= 1, "size {}x{}", width, height);
    m_names = stack_names(m_sequences, width, height);
}

std::optional<int> PatternStack::index_of(std::string_view name) const {
    const auto it = std::find(m_names.begin(), m_names.end(), name);
    if (it == m_names.end()) return std::nullopt;
    return static_cast<int>(it - m_names.begin());
}

std::vector<PatternImage> PatternStack::render() const { return render(m_width, m_height); }

std::vector<PatternImage> PatternStack::render(int width, int height) const {
    DS_CHECK(width >= 1 && height >= 1, "size {}x{}", width, height);
    std::vector<PatternImage> out;
    const Renderer r{width, height, out};
    int image_count = 0;
    for (const PatternSequence& sequence : m_sequences) {
        std::visit(Overloaded{
                       [&](const GrayCodeSequence& s) { r.gray(s); },
                       [&](const PhaseShiftSequence& s) { r.phase(s); },
                       [&](const DotsSequence& s) { r.dots(s); },
                       [&](const ImageSequence& s) { r.image(s, image_count++); },
                       [&](const UniformSequence& s) {
                           r.constant("uniform", static_cast<float>(s.value));
                       },
                   },
                   sequence);
    }
    return out;
}

nlohmann::json PatternStack::to_json() const {
    nlohmann::json sequences = nlohmann::json::array();
    for (const PatternSequence& s : m_sequences) sequences.push_back(sequence_json(s));
    return {{"sequences", sequences}, {"names", m_names}};
}

PatternStack read_pattern_stack(const sim::Params& parent, int width, int height,
                                PatternImages images) {
    DS_CHECK(width >= 1 && height >= 1, "size {}x{}", width, height);
    if (!parent.has("patterns")) {
        parent.record("patterns", nlohmann::json::array({sequence_json(GrayCodeSequence{})}));
        return PatternStack({GrayCodeSequence{}}, width, height);
    }
    const nlohmann::json& raw = parent.raw("patterns");
    if (raw.is_array()) {
        if (raw.empty()) parent.fail("patterns", "must hold at least one pattern sequence");
        return PatternStack(read_sequences(parent.objects("patterns"), width, height, images),
                            width, height);
    }
    if (!raw.is_object()) {
        parent.fail_value("patterns",
                          "must be an array of pattern sequences or an object "
                          "with \"sequences\" and \"names\"");
    }
    const Params block = parent.object("patterns");
    block.allow_only({"sequences", "names"});
    if (!block.raw("sequences").is_array() || block.raw("sequences").empty()) {
        block.fail_value("sequences", "must be a non-empty array of pattern sequences");
    }
    PatternStack stack(read_sequences(block.objects("sequences"), width, height, images), width,
                       height);
    const nlohmann::json& names = block.raw("names");
    if (names != nlohmann::json(stack.names())) {
        block.fail_value("names", fmt::format("must match the sequences for a {}x{} projector, "
                                              "expected {}",
                                              width, height, nlohmann::json(stack.names()).dump()));
    }
    return stack;
}

PatternStack pattern_stack_from_json(const nlohmann::json& document, const std::string& file,
                                     int width, int height, PatternImages images) {
    const Params root = Params::root(document, file);
    return read_pattern_stack(root, width, height, images);
}

std::vector<sim::Vec2d> dot_centres(const DotsSequence& dots, int width, int height) {
    std::vector<sim::Vec2d> centres;
    for (int j = 0; j < height; ++j) {
        for (int i = 0; i < width; ++i) {
            const auto pixel = static_cast<std::uint32_t>(j * width + i);
            sim::RandomSequence rng(dots.seed, 0, 0, sim::RngPurpose::kFixedPattern, pixel,
                                    kDotsSample);
            if (rng.uniform() >= dots.density) continue;
            const double du = rng.uniform() - 0.5;
            const double dv = rng.uniform() - 0.5;
            centres.emplace_back(i + du, j + dv);
        }
    }
    return centres;
}

}  // namespace depthsim::sensors
