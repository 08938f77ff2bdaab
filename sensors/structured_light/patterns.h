#pragma once
// Projector pattern stacks for structured light: Gray code, phase shifting,
// pseudo-random dots, user images and uniform frames, concatenated in the order the
// scene file lists them. Shared by the structured-light sensor (which projects them)
// and the decoder (which reads their names and parameters from a frame's sidecar).
//
// Scene-file block: "patterns": [ {sequence}, ... ]
//
//   type        key          type / unit        default     range / meaning
//   gray_code   axes         string             "both"      "columns" | "rows" | "both"
//               inverted     bool               true        each bit followed by its inverse
//               white_black  bool               true        starts with "white", "black"
//   phase_shift steps        integer            4           >= 3
//               periods_px   array of numbers   [16]        each > 0, projector pixels
//               axes         string             "columns"   "columns" | "rows" | "both"
//   dots        density      number             0.1         (0, 1]: share of pixels that
//                                                           are dot centres
//               radius_px    number             1.0         > 0, disc radius
//               seed         integer            1           >= 0
//   image       path         string             required    relative to the scene file; the
//                                                           projector's size; 8/16-bit/float
//   uniform     value        number             1.0         [0, 1]
//
// Pattern values are in [0, 1] (1 = full projector power), one per projector pixel,
// row-major, top row first. Coordinates follow sim/conventions.h: the centre of
// projector pixel (i, j) is at (u, v) = (i, j).
//
//   gray code   bit b (b = 0 is the most significant) of the binary-reflected Gray
//               code of the column index i (rows: j), ceil(log2(width)) bits
//               (resp. height); value 1 where the bit is set.
//   phase shift 0.5 + 0.5 cos(2 pi x / p - 2 pi n / N) at x = i (rows: x = j),
//               n = 0 .. N-1, for each period p (columns first, then rows).
//   dots        each pixel is a dot centre with probability `density` (Philox from
//               the seed), the centre jittered uniformly within the pixel; dots are
//               discs of radius radius_px with a one-pixel linear anti-aliased edge.
//
// Names, in stack order: "white", "black", "gray.col.<b>", "gray.col.<b>.inv", ...,
// "gray.row.<b>", ...; "phase.col.p<period>.s<n>" (period printed with {:g}),
// "phase.row.p<period>.s<n>"; "dots"; "image.<k>" (k counts image sequences from 0);
// "uniform".

#include "sim/math.h"
#include "sim/params.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace depthsim::sensors {

/// Binary-reflected Gray code of `index`.
constexpr std::uint32_t gray_encode(std::uint32_t index) { return index ^ (index >> 1); }

/// The index whose binary-reflected Gray code is `gray` (inverse of gray_encode).
constexpr std::uint32_t gray_decode(std::uint32_t gray) {
    gray ^= gray >> 16;
    gray ^= gray >> 8;
    gray ^= gray >> 4;
    gray ^= gray >> 2;
    gray ^= gray >> 1;
    return gray;
}

/// ceil(log2(count)): the Gray-code bits needed to tell `count` >= 1 indices apart.
int gray_bit_count(int count);

/// Which projector axes a sequence codes.
enum class PatternAxes { kColumns, kRows, kBoth };

struct GrayCodeSequence {
    PatternAxes axes = PatternAxes::kBoth;
    bool inverted = true;
    bool white_black = true;
};

struct PhaseShiftSequence {
    int steps = 4;
    std::vector<double> periods_px{16.0};
    PatternAxes axes = PatternAxes::kColumns;
};

struct DotsSequence {
    double density = 0.1;
    double radius_px = 1.0;
    std::uint64_t seed = 1;
};

struct ImageSequence {
    std::string path;           ///< as written in the file (relative to it)
    std::vector<float> values;  ///< width * height in [0, 1]; empty when not loaded
};

struct UniformSequence {
    double value = 1.0;
};

using PatternSequence = std::variant<GrayCodeSequence, PhaseShiftSequence, DotsSequence,
                                     ImageSequence, UniformSequence>;

/// One projector image of a stack: its name and width * height values in [0, 1].
struct PatternImage {
    std::string name;
    std::vector<float> values;
};

/// The parsed sequences of one projector, for a fixed projector size. Immutable;
/// const methods are thread-safe.
class PatternStack {
  public:
    PatternStack() = default;
    /// Builds the names; throws InternalError (DS_CHECK) on a size < 1.
    PatternStack(std::vector<PatternSequence> sequences, int width, int height);

    int width() const { return m_width; }
    int height() const { return m_height; }
    const std::vector<PatternSequence>& sequences() const { return m_sequences; }
    /// Names of the images in stack order (the frame channel pattern.<k> holds names()[k]).
    const std::vector<std::string>& names() const { return m_names; }
    std::size_t size() const { return m_names.size(); }
    /// Index of the first image called `name`, or nullopt.
    std::optional<int> index_of(std::string_view name) const;

    /// Every image of the stack at the stored projector size; deterministic.
    std::vector<PatternImage> render() const;
    /// The same at `width` x `height`; throws sim::Error if an image sequence's size
    /// differs from it.
    std::vector<PatternImage> render(int width, int height) const;

    /// {"sequences": [resolved sequences as in the scene file], "names": [...]}.
    nlohmann::json to_json() const;

  private:
    std::vector<PatternSequence> m_sequences;
    int m_width = 0;
    int m_height = 0;
    std::vector<std::string> m_names;
};

/// Whether image sequences load their files (the sensor needs them; a decoder
/// reading a sidecar does not, and may not have them).
enum class PatternImages { kLoad, kSkip };

/// Reads `parent`'s "patterns" key for a projector of `width` x `height` pixels: either
/// the scene-file array of sequences, or the object written by PatternStack::to_json()
/// (whose "names" must then match). Absent: one default gray_code sequence. Throws
/// ConfigError naming the JSON path of a bad key; image paths are relative to
/// parent.file(). Records the resolved defaults in `parent`.
PatternStack read_pattern_stack(const sim::Params& parent, int width, int height,
                                PatternImages images = PatternImages::kLoad);

/// read_pattern_stack() on a parsed document (a sidecar or calibration file) read from
/// `file`; other keys of `document` are left alone.
PatternStack pattern_stack_from_json(const nlohmann::json& document, const std::string& file,
                                     int width, int height,
                                     PatternImages images = PatternImages::kSkip);

/// Dot centres of a dots sequence in projector pixels (u, v), in row-major order of the
/// pixel they belong to; a pure function of (seed, width, height, density).
std::vector<sim::Vec2d> dot_centres(const DotsSequence& dots, int width, int height);

}  // namespace depthsim::sensors
