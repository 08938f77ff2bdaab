#include "scenes/object_blocks.h"

#include "scenes/asset_error.h"
#include "scenes/gltf_import.h"
#include "scenes/shapes.h"
#include "scenes/texture_block.h"
#include "scenes/transform_block.h"

#include <fmt/format.h>

#include <limits>

namespace depthsim::scenes {

using sim::Range;
using sim::Vec3d;

sim::Material read_material(const sim::Params& block, const std::string& default_name) {
    sim::Material m;
    m.name = block.string("name", default_name);
    const std::string model =
        block.choice("model", {"gltf", "lambertian", "mirror", "absorber"}, "gltf");
    m.model = model == "lambertian" ? sim::SurfaceModel::kLambertian
              : model == "mirror"   ? sim::SurfaceModel::kMirror
              : model == "absorber" ? sim::SurfaceModel::kAbsorber
                                    : sim::SurfaceModel::kGltf;
    if (const auto texture = block.optional_object("texture")) {
        if (block.has("base_color")) {
            block.fail("base_color",
                       "cannot be given with \"texture\" (its color0 and color1 "
                       "are the base colour)");
        }
        m.procedural = read_procedural_texture(*texture);
    } else {
        const Vec3d color = block.vec3("base_color", Vec3d::Constant(0.8), Range::closed(0.0, 1.0));
        m.base_color = sim::Vec4d(color.x(), color.y(), color.z(), 1.0);
    }
    m.roughness = block.number("roughness", 0.5, Range::closed(0.0, 1.0));
    m.metallic = block.number("metallic", 0.0, Range::closed(0.0, 1.0));
    if (block.has("nir_reflectance")) {
        m.nir_reflectance = block.number("nir_reflectance", Range::closed(0.0, 1.0));
    }
    if (block.has("emission_w_m2_sr")) {
        if (block.raw("emission_w_m2_sr").is_number()) {
            m.emissive = Vec3d::Constant(block.number("emission_w_m2_sr", Range::non_negative()));
        } else {
            m.emissive = block.vec3("emission_w_m2_sr", Range::non_negative());
        }
    }
    m.emission_nir_w_m2_sr = block.number("emission_nir_w_m2_sr", 0.0, Range::non_negative());
    block.finish();
    return m;
}

void read_object(const sim::Params& block, std::size_t index, sim::SceneDesc& world) {
    const std::string shape = block.choice("shape", {"plane", "box", "sphere", "disc"});
    const std::string name = block.string("name", fmt::format("objects/{}:{}", index, shape));
    const auto material_index = static_cast<std::uint32_t>(world.materials.size());
    if (const auto material = block.optional_object("material")) {
        world.materials.push_back(read_material(*material, name));
    } else {
        sim::Material m;
        m.name = name;
        m.base_color = {0.8, 0.8, 0.8, 1.0};
        m.roughness = 0.5;
        world.materials.push_back(m);
        block.record("material", {{"name", name},
                                  {"base_color", {0.8, 0.8, 0.8}},
                                  {"roughness", 0.5},
                                  {"metallic", 0.0}});
    }

    sim::Prototype prototype;
    prototype.name = name;
    if (shape == "plane") {
        prototype.geometries.emplace_back(
            make_plane(block.vec2("size_m", Range::positive()), material_index));
    } else if (shape == "box") {
        prototype.geometries.emplace_back(
            make_box(block.vec3("size_m", Range::positive()), material_index));
    } else if (shape == "disc") {
        prototype.geometries.emplace_back(
            make_disc(block.number("radius_m", Range::positive()), material_index));
    } else {
        sim::Sphere sphere;
        sphere.radius = block.number("radius_m", Range::positive());
        sphere.material = material_index;
        prototype.geometries.emplace_back(sphere);
    }
    const sim::Affine3d rest = read_optional_transform(block);
    auto trajectory = read_object_trajectory(block, rest);
    block.finish();

    sim::Instance instance(name, static_cast<std::uint32_t>(world.prototypes.size()),
                           trajectory ? trajectory->at(0.0) : rest);
    instance.trajectory = std::move(trajectory);
    world.instances.push_back(std::move(instance));
    world.prototypes.push_back(std::move(prototype));
}

void read_asset(const sim::Params& block, std::size_t /*index*/,
                const std::filesystem::path& scene_dir, sim::SceneDesc& world,
                std::vector<std::string>& warnings) {
    const std::string relative = block.string("gltf");
    if (relative.empty()) block.fail("gltf", "must name a .gltf or .glb file");
    const std::filesystem::path path = scene_dir / relative;
    const std::string name = block.string("name", std::filesystem::path(relative).stem().string());
    GltfOptions options;
    options.world_from_asset = read_optional_transform(block);
    options.trajectory = read_object_trajectory(block, options.world_from_asset);
    if (const auto clip = block.optional_object("gltf_animation")) {
        if (clip->has("name") == clip->has("index")) {
            clip->fail("name", "give the animation's name or its index, one of the two");
        }
        if (clip->has("name")) options.animation.name = clip->string("name");
        if (clip->has("index")) {
            options.animation.index =
                static_cast<int>(clip->integer("index", 0, std::numeric_limits<int>::max()));
        }
        options.animation.timing.offset_s = clip->number("time_offset_s", 0.0, Range::any());
        options.animation.timing.speed = clip->number("speed", 1.0, Range::any());
        options.animation.timing.loop = clip->boolean("loop", true);
        clip->finish();
    }
    const double emission_scale = block.number("emission_scale", 1.0, Range::non_negative());
    const std::optional<double> nir =
        block.optional_number("nir_reflectance", Range::closed(0.0, 1.0));
    block.finish();
    const std::size_t first_material = world.materials.size();
    try {
        GltfImport imported = import_gltf(path, options, name, world);
        for (std::size_t m = first_material; m < world.materials.size(); ++m) {
            world.materials[m].emissive_strength *= emission_scale;
            if (nir) world.materials[m].nir_reflectance = *nir;
        }
        for (std::string& w : imported.warnings) warnings.push_back(std::move(w));
    } catch (const gltf::AnimationChoiceError& e) {
        block.fail("gltf_animation", fmt::format("\"{}\": {}", relative, e.what()));
    } catch (const AssetError& e) {
        block.fail("gltf", fmt::format("cannot load \"{}\": {}", relative, e.what()));
    }
}

}  // namespace depthsim::scenes
