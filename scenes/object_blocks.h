#pragma once
// Readers for the world blocks of the scene file: "objects" (procedural shapes),
// "assets" (glTF files) and "lights". Each appends to a sim::SceneDesc.

#include "sim/params.h"
#include "sim/scene_desc.h"

#include <filesystem>
#include <string>
#include <vector>

namespace depthsim::scenes {

/// Reads one element of "objects" and appends its material, prototype and instance.
void read_object(const sim::Params& block, std::size_t index, sim::SceneDesc& world);

/// Reads one element of "assets"; glTF paths are relative to `scene_dir`. Appends
/// warnings about approximations (skins, animation) to `warnings`.
void read_asset(const sim::Params& block, std::size_t index, const std::filesystem::path& scene_dir,
                sim::SceneDesc& world, std::vector<std::string>& warnings);

/// Reads one element of "lights".
void read_light(const sim::Params& block, sim::SceneDesc& world);

/// Reads a "material" block (name, model, base_color or a procedural texture,
/// roughness, metallic, nir_reflectance, emission_w_m2_sr, emission_nir_w_m2_sr).
sim::Material read_material(const sim::Params& block, const std::string& default_name);

}  // namespace depthsim::scenes
