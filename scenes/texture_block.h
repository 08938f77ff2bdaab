#pragma once
// The "texture" block of a scene-file material: a procedural pattern
// (sim/procedural_texture.h) giving the base colour between two colours.

#include "sim/params.h"
#include "sim/procedural_texture.h"

namespace depthsim::scenes {

/// Reads a material's "texture" block (keys: scenes/texture_block.cpp). Throws
/// ConfigError naming the key for a bad or unknown key, or a key of another type.
sim::ProceduralTexture read_procedural_texture(const sim::Params& block);

}  // namespace depthsim::scenes
