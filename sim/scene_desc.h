#pragma once
// The in-memory scene description: what scenes/ fills in from files and what the
// renderer reads. Plain data; sim::Scene (sim/scene.h) builds the immutable,
// ray-traceable scene from it.
//
// Conventions: world frame is glTF's (right-handed, y up, metres). Every surface is
// two-sided. Ids written to ground truth are 1-based indices into `instances` and
// `materials`; 0 means "no surface".

#include "sim/bsdf.h"
#include "sim/camera_model.h"
#include "sim/math.h"
#include "sim/procedural_texture.h"
#include "sim/skin.h"
#include "sim/spectrum.h"
#include "sim/trajectory.h"

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <variant>
#include <vector>

namespace depthsim::sim {

/// How texture coordinates outside [0, 1] are mapped (glTF sampler wrap modes).
enum class Wrap { kRepeat, kClampToEdge, kMirroredRepeat };

/// A texture image, decoded to linear values (sRGB colour textures are converted
/// when loaded). Rows are stored top row first; texel (0, 0) is at uv (0, 0).
struct Texture {
    std::string name;
    int width = 0;
    int height = 0;
    std::vector<Vec4f> texels;  // width * height, row-major, linear RGBA
};

/// A material's reference to a texture: which one, which TEXCOORD_n, how it wraps.
struct TextureRef {
    int texture = -1;  // index into SceneDesc::textures, -1 = none
    int texcoord = 0;  // 0 or 1
    Wrap wrap_s = Wrap::kRepeat;
    Wrap wrap_t = Wrap::kRepeat;
    bool valid() const { return texture >= 0; }
};

/// glTF 2.0 metallic-roughness material. Factors multiply their textures.
struct Material {
    std::string name;
    SurfaceModel model = SurfaceModel::kGltf;  // or the limiting cases for tests
    Vec4d base_color{1.0, 1.0, 1.0, 1.0};      // linear RGBA
    TextureRef base_color_texture;             // RGBA, multiplies base_color
    /// A procedural pattern (sim/procedural_texture.h); when active its colours replace
    /// the RGB of base_color (vertex colours and base_color_texture still multiply).
    ProceduralTexture procedural;
    double metallic = 0.0;                  // [0, 1]
    double roughness = 1.0;                 // [0, 1], perceptual (alpha = roughness^2)
    TextureRef metallic_roughness_texture;  // G = roughness, B = metallic
    TextureRef normal_texture;              // tangent-space normal map
    double normal_scale = 1.0;
    /// Visible reflectance in the NIR band; NaN = the luminance of the visible
    /// base colour at the point (so IR sensors see plausible reflectances).
    double nir_reflectance = std::numeric_limits<double>::quiet_NaN();
    /// Emitted radiance (W/(m^2 sr)) = emissive * emissive texture * emissive_strength
    /// in R, G, B, and emission_nir_w_m2_sr in NIR; both sides of the surface emit.
    Vec3d emissive{0.0, 0.0, 0.0};
    TextureRef emissive_texture;
    double emissive_strength = 1.0;
    double emission_nir_w_m2_sr = 0.0;
    bool emits() const { return emissive.maxCoeff() > 0.0 || emission_nir_w_m2_sr > 0.0; }
};

/// An indexed triangle mesh in its object frame (float, as stored in glTF).
/// Attribute arrays are empty or have one entry per vertex.
struct TriangleMesh {
    std::vector<Vec3f> positions;
    std::vector<Vec3f> normals;                   // unit; empty = use the geometric normal
    std::vector<Vec4f> tangents;                  // xyz unit, w = handedness (+1/-1)
    std::array<std::vector<Vec2f>, 2> texcoords;  // TEXCOORD_0, TEXCOORD_1
    std::vector<Vec4f> colors;                    // COLOR_0 as linear RGBA
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::uint32_t material = 0;  // index into SceneDesc::materials
};

/// An analytic sphere in its object frame.
struct Sphere {
    Vec3d center{0.0, 0.0, 0.0};
    double radius = 1.0;
    std::uint32_t material = 0;
};

using Geometry = std::variant<TriangleMesh, Sphere>;

/// Geometry placed by instances: one glTF mesh (its primitives) or one procedural
/// shape. Shared by every instance that uses it (Embree instancing, no copies).
/// A skinned prototype (sim/skin.h) deforms with time: `geometries` hold it at scene time
/// 0, and sim::Scene poses it at its own time.
struct Prototype {
    std::string name;
    std::vector<Geometry> geometries;
    std::shared_ptr<const Skin> skin;  // null: rigid
    bool deforms() const { return skin && skin->moving(); }
};

/// One placement of a prototype in the world. A moving instance has a trajectory: at scene
/// time t its transform is trajectory->at(t) * parent_from_object (an object's own
/// transform, or a glTF asset's placement above the node's transform in the asset);
/// world_from_object is then the transform at t = 0.
struct Instance {
    Instance() = default;
    Instance(std::string name_, std::uint32_t prototype_, const Affine3d& world_from_object_)
        : name(std::move(name_)), prototype(prototype_), world_from_object(world_from_object_) {}

    std::string name;
    std::uint32_t prototype = 0;
    Affine3d world_from_object = Affine3d::Identity();
    std::shared_ptr<const Trajectory> trajectory;  // null: still
    Affine3d parent_from_object = Affine3d::Identity();
    /// The transform at scene time `time_s`.
    Affine3d world_from_object_at(double time_s) const {
        return trajectory ? Affine3d(trajectory->at(time_s) * parent_from_object)
                          : world_from_object;
    }
    bool moving() const { return trajectory && trajectory->moving(); }
};

/// How the intensity of a point emitter varies with direction, relative to its
/// peak; Scene normalises it so the emitter's total radiant power is its power_w.
struct EmissionProfile {
    enum class Kind {
        kIsotropic,    // the same in every direction
        kCosinePower,  // cos(theta)^exponent in front of the emitter, 0 behind (a LED)
        kSpot,         // 1 inside inner_rad, smoothstep to 0 at outer_rad
        kTable,        // linear interpolation of (angle, relative intensity) samples
    };
    Kind kind = Kind::kIsotropic;
    Vec3d axis{0.0, 0.0, 1.0};  // world, unit: where theta = 0
    double exponent = 1.0;
    double inner_rad = 0.0;
    double outer_rad = 0.0;
    std::vector<double> table_angle_rad;  // increasing, from 0
    std::vector<double> table_value;      // >= 0, same length
};

/// A point emitter (isotropic, LED-like, spot); radiant power per band (W).
struct PointLight {
    Vec3d position_m{0.0, 0.0, 0.0};
    Spectrum power_w = Spectrum::Zero();
    EmissionProfile profile;
};

/// A distant light; `direction` is the unit direction the light travels in, and
/// irradiance is measured on a surface facing the light (W/m^2 per band).
struct DirectionalLight {
    Vec3d direction{0.0, -1.0, 0.0};
    Spectrum irradiance_w_m2 = Spectrum::Zero();
};

/// Uniform environment radiance arriving from every direction (W/(m^2 sr) per band).
struct AmbientLight {
    Spectrum radiance_w_m2_sr = Spectrum::Zero();
};

/// An inverse pinhole camera that emits an image: pixel (i, j) of `pattern`
/// (values in [0, 1], row-major, top row first) sends `power_w * value / pixel
/// count` into the solid angle the lens model maps onto that pixel, so an
/// all-white pattern emits power_w in total.
///
/// Defocus (aperture_diameter_m > 0): a thin lens of that aperture, centred on the
/// projector's origin in its z = 0 plane, focused on the plane z = focus_distance_m
/// (projector frame). Light reaching a point x through aperture point a comes from
/// the pattern pixel the pinhole maps the focus-plane point of the line a -> x onto,
/// so the pattern is sharp on the focus plane and blurred by a disc of diameter
/// fx * aperture * |1/z - 1/focus| px elsewhere. With aperture 0 the projector is the
/// exact pinhole above.
///
/// Pixel blur (psf_sigma_px > 0): the projection optics spread each pixel's light by
/// a Gaussian of that standard deviation (px) on the image plane, truncated at 4 sigma
/// and renormalised, so the light at image point (u, v) is sum_ij pattern_ij w(i - u)
/// w(j - v) with w the pixel box convolved with the Gaussian (sim/emitters.h,
/// pattern_footprint). Each pixel still sends its whole power, now also beyond the
/// image border by the blur's reach; with 0 the pixels are hard boxes.
struct ProjectorLight {
    Affine3d world_from_projector = Affine3d::Identity();  // OpenCV camera frame
    std::shared_ptr<const CameraModel> lens;
    std::vector<float> pattern;
    Spectrum power_w = Spectrum::Zero();
    double aperture_diameter_m = 0.0;  // 0: pinhole
    double focus_distance_m = kInf;    // z-depth in focus (projector frame), m
    double psf_sigma_px = 0.0;         // Gaussian pixel blur, px; 0: box pixels
};

using Light = std::variant<PointLight, DirectionalLight, AmbientLight, ProjectorLight>;

struct SceneDesc {
    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<Prototype> prototypes;
    std::vector<Instance> instances;
    std::vector<Light> lights;
};

}  // namespace depthsim::sim
