// A material's procedural "texture" block. Keys of one type are refused in another.
//
// | key             | type      | unit      | default        | range / meaning                    |
// |-----------------|-----------|-----------|----------------|------------------------------------|
// | type            | string    |           | required       | checker, stripes, value_noise      |
// | space           | string    |           | "uv"           | uv (TEXCOORD_0), object, world     |
// | color0, color1  | [3]       | linear    | 0.1, 0.9 grey  | [0, 1]; colour at t = 0 and t = 1  |
// | roughness       | [2]       |           | material's     | [0, 1]; roughness at t = 0, t = 1  |
// | nir_reflectance | [2]       |           | material's     | [0, 1]; NIR at t = 0, t = 1        |
// | period          | number    | uv or m   | 0.1            | > 0; checker cell / stripe period  |
// | axis            | string    |           | "u" or "x"     | stripes: u, v (uv); x, y, z (m)    |
// | duty            | number    |           | 0.5            | stripes: (0, 1), share with t = 1  |
// | scale           | number    | uv or m   | 0.05           | > 0; value_noise lattice spacing   |
// | octaves         | int       |           | 4              | value_noise: 1..16                 |
// | gain            | number    |           | 0.5            | value_noise: (0, 1]                |
// | seed            | int       |           | 0              | value_noise: >= 0                  |

#include "scenes/texture_block.h"

#include <limits>
#include <string>

namespace depthsim::scenes {

using sim::ProceduralTexture;
using sim::Range;

namespace {

void read_stripes(const sim::Params& block, ProceduralTexture& t) {
    t.period = block.number("period", 0.1, Range::positive());
    t.duty = block.number("duty", 0.5, Range::open(0.0, 1.0));
    if (t.space == sim::TextureSpace::kUv) {
        t.axis = block.choice("axis", {"u", "v"}, "u") == "u" ? 0 : 1;
    } else {
        const std::string axis = block.choice("axis", {"x", "y", "z"}, "x");
        t.axis = axis == "x" ? 0 : axis == "y" ? 1 : 2;
    }
}

void read_noise(const sim::Params& block, ProceduralTexture& t) {
    t.scale = block.number("scale", 0.05, Range::positive());
    t.octaves = static_cast<int>(block.integer("octaves", 4, 1, 16));
    t.gain = block.number("gain", 0.5, Range{0.0, 1.0, true, false});
    t.seed = static_cast<std::uint64_t>(
        block.integer("seed", 0, 0, std::numeric_limits<std::int64_t>::max()));
}

}  // namespace

ProceduralTexture read_procedural_texture(const sim::Params& block) {
    ProceduralTexture t;
    const std::string type = block.choice("type", {"checker", "stripes", "value_noise"});
    const std::string space = block.choice("space", {"uv", "object", "world"}, "uv");
    t.space = space == "object"  ? sim::TextureSpace::kObject
              : space == "world" ? sim::TextureSpace::kWorld
                                 : sim::TextureSpace::kUv;
    t.color0 = block.vec3("color0", t.color0, Range::closed(0.0, 1.0));
    t.color1 = block.vec3("color1", t.color1, Range::closed(0.0, 1.0));
    if (block.has("roughness")) {
        const auto r = block.numbers("roughness", 2, Range::closed(0.0, 1.0));
        t.mix_roughness = true;
        t.roughness = {r[0], r[1]};
    }
    if (block.has("nir_reflectance")) {
        const auto r = block.numbers("nir_reflectance", 2, Range::closed(0.0, 1.0));
        t.mix_nir = true;
        t.nir_reflectance = {r[0], r[1]};
    }
    if (type == "checker") {
        t.kind = ProceduralTexture::Kind::kChecker;
        t.period = block.number("period", 0.1, Range::positive());
    } else if (type == "stripes") {
        t.kind = ProceduralTexture::Kind::kStripes;
        read_stripes(block, t);
    } else {
        t.kind = ProceduralTexture::Kind::kValueNoise;
        read_noise(block, t);
    }
    block.finish();
    return t;
}

}  // namespace depthsim::scenes
