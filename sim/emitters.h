#pragma once
// Every source of light in a scene, for next-event estimation: point emitters
// (isotropic, LED-like and spot profiles), directional lights, the ambient
// environment, projectors, and emissive surfaces (glTF emissive materials) as one
// group of area lights chosen by their power. Radiometric units throughout:
// power W, intensity W/sr, irradiance W/m^2, radiance W/(m^2 sr), per band.

#include "sim/math.h"
#include "sim/scene_desc.h"
#include "sim/spectrum.h"

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

namespace depthsim::sim {

/// Light arriving at a point from one emitter, drawn for next-event estimation.
/// The estimate of reflected radiance is f(wo, wi) * radiance * |cos| / pdf.
struct LightSample {
    Vec3d wi{0.0, 0.0, 1.0};  // unit, from the point toward the emitter
    double distance = kInf;   // to the emitting point (kInf: directional, environment)
    /// Incident radiance for area lights and the environment; for delta emitters the
    /// irradiance on a surface facing them (intensity / distance^2, or E).
    Spectrum radiance = Spectrum::Zero();
    double pdf = 1.0;   // solid-angle density (1 for delta emitters)
    bool delta = true;  // a point, directional or projector emitter (no MIS)
    /// Projectors: the row-major index of the pattern pixel the light comes from (-1
    /// for every other emitter); with a pixel blur, the image pixel nearest to
    /// emitter_uv, and the light is a weighted sum of pattern_footprint's pixels.
    std::int64_t emitter_pixel = -1;
    /// Projectors: the point of the projector's image (u, v) px the light leaves from.
    Vec2d emitter_uv{0.0, 0.0};
};

/// One emissive triangle of the area-light group, in the world frame.
struct EmissiveTriangle {
    std::uint32_t instance = 0;
    std::uint32_t geometry = 0;
    std::uint32_t primitive = 0;
    Vec3d p0{0, 0, 0}, e1{0, 0, 0}, e2{0, 0, 0};
    Vec3d normal{0, 0, 1};  // unit
    double area_m2 = 0.0;
};

/// Emitted radiance (W/(m^2 sr) per band) of `material` at texture coordinates
/// `texcoords` (NaN where the mesh has none): emissive factor x texture x strength
/// in R, G, B and the NIR emission.
Spectrum emitted_radiance(const SceneDesc& desc, const Material& material,
                          const std::array<Vec2d, 2>& texcoords);

/// Relative intensity of `profile` in a direction at cos(theta) from its axis, in [0, 1].
double profile_value(const EmissionProfile& profile, double cos_theta);

/// Cosines beyond which a spot profile is certainly 1 (inside the inner cone by more than
/// 1e-9 rad) or 0 (outside the outer cone by as much), where profile_value need not take
/// the arc cosine; never met for other kinds.
struct ProfileShortcut {
    double one_at_or_above = 2.0;
    double zero_at_or_below = -2.0;
};
ProfileShortcut profile_shortcut(const EmissionProfile& profile);
/// profile_value(profile, cos_theta), to the bit, skipping the arc cosine where `shortcut`
/// (profile_shortcut(profile)) settles the value.
double profile_value(const EmissionProfile& profile, const ProfileShortcut& shortcut,
                     double cos_theta);

/// The integral of profile_value over the sphere (sr), by quadrature.
double profile_integral(const EmissionProfile& profile);

class Emitters {
  public:
    /// Collects the emitters of `desc`: its lights and its emissive triangles.
    /// Keeps a reference to `desc`, which must outlive it. The emissive triangles are
    /// placed by `world_from_object` (one per instance: the instances' transforms at the
    /// scene's time), or by the instances' world_from_object when it is empty, with the
    /// geometry of `prototypes` (one per prototype: skinned ones posed at that time; empty:
    /// the description's).
    explicit Emitters(const SceneDesc& desc, std::span<const Affine3d> world_from_object = {},
                      std::span<const Prototype* const> prototypes = {});

    /// Number of light-sampling strategies: one per light, plus one for all
    /// emissive triangles if there are any.
    int strategy_count() const { return static_cast<int>(m_strategies.size()); }

    /// The light a strategy samples: its index into SceneDesc::lights, or
    /// kSourceEnvironment (-1) / kSourceSurface (-2) (sim/path_tracer.h).
    int strategy_source(int index) const;

    /// How many uniform numbers strategy `index` uses: 0 for delta emitters (2 for a
    /// defocused projector's aperture point), 2 for the environment, 3 for the area
    /// lights.
    int sample_dimensions(int index) const;

    /// Draws light from strategy `index` arriving at point `p` (world) whose
    /// shading side has unit normal `n`, from uniform numbers u1, u2, u3 in [0, 1).
    std::optional<LightSample> sample(int index, const Vec3d& p, const Vec3d& n, double u1,
                                      double u2, double u3) const;

    /// Solid-angle density with which the area-light strategy draws the direction
    /// toward a point of emissive primitive (instance, geometry, primitive) seen at
    /// `distance` with |cos| = `cos_light` at the emitter; 0 if not an area light.
    double area_pdf(std::uint32_t instance, std::uint32_t geometry, std::uint32_t primitive,
                    double distance, double cos_light) const;

    /// The scene description the emitters were collected from.
    const SceneDesc& desc() const { return m_desc; }

    /// Radiance of the environment (rays that leave the scene), uniform.
    const Spectrum& environment() const { return m_environment; }
    bool has_environment() const { return m_environment.maxCoeff() > 0.0; }
    /// Solid-angle density of the environment strategy toward `dir` from a point
    /// with normal `n` (cosine-weighted about n).
    double environment_pdf(const Vec3d& n, const Vec3d& dir) const;

    const std::vector<EmissiveTriangle>& emissive_triangles() const { return m_triangles; }
    /// Whether a ray can hit emission at all: an emissive material or the environment.
    /// When not, a path's last continuation ray can find nothing and is not traced.
    bool has_hittable_emission() const { return m_emissive_materials || has_environment(); }

    /// Radiant intensity (W/sr per band) of a point light toward unit world
    /// direction `out` (pointing away from the light).
    Spectrum intensity(std::size_t light_index, const Vec3d& out) const;

  private:
    bool m_emissive_materials = false;
    enum class Kind { kPoint, kDirectional, kAmbient, kProjector, kArea };
    struct Strategy {
        Kind kind;
        std::size_t light;  // index into the scene's lights (unused for kArea)
    };
    std::optional<LightSample> sample_area(const Vec3d& p, double u1, double u2, double u3) const;
    std::optional<LightSample> sample_projector(const ProjectorLight& light, const Vec3d& p,
                                                double u1, double u2) const;
    void collect_triangles(std::span<const Affine3d> world_from_object,
                           std::span<const Prototype* const> prototypes);

    const SceneDesc& m_desc;
    std::vector<Strategy> m_strategies;
    std::vector<double> m_profile_integral;           // per light (point lights only)
    std::vector<ProfileShortcut> m_profile_shortcut;  // per light (point lights only)
    Spectrum m_environment = Spectrum::Zero();
    std::vector<EmissiveTriangle> m_triangles;
    std::vector<double> m_triangle_cdf;   // cumulative selection probabilities, last = 1
    std::vector<double> m_triangle_prob;  // selection probability of each triangle
    struct TriangleKey {
        std::uint32_t instance, geometry, primitive;
        bool operator==(const TriangleKey&) const = default;
    };
    struct TriangleKeyHash {
        std::size_t operator()(const TriangleKey& k) const {
            return (std::size_t{k.instance} * 0x9E3779B97F4A7C15ull) ^
                   (std::size_t{k.geometry} * 0xC2B2AE3D27D4EB4Full) ^ k.primitive;
        }
    };
    std::unordered_map<TriangleKey, std::uint32_t, TriangleKeyHash> m_triangle_index;
};

/// Radiant intensity of a projector toward unit world direction `out`: the pixel
/// the lens maps `out` onto sends power_w * value / pixels into that pixel's solid
/// angle, so intensity = power per pixel * |d(u, v) / d(omega)| (with a pixel blur,
/// the blurred value at the image point, pattern_footprint).
Spectrum projector_intensity(const ProjectorLight& light, const Vec3d& out);

/// The pattern pixel a projector's pinhole maps direction `d` (projector frame, any
/// length) onto, the image point (u, v) px, and the density |d(u, v) / d(omega)|
/// (px/sr) there; nullopt behind the projector, beyond its lens's fold or outside its
/// image (with a pixel blur: farther outside than the blur reaches, and `index` is then
/// the image pixel nearest to (u, v)).
struct ProjectorPixel {
    std::int64_t index = -1;  // row-major into the pattern
    Vec2d uv{0.0, 0.0};
    double density_px_sr = 0.0;
};
std::optional<ProjectorPixel> projector_pixel(const ProjectorLight& light, const Vec3d& d);

/// The pattern pixels whose light a blurred projector (ProjectorLight::psf_sigma_px >
/// 0) sends from its image point (u, v): pixel (i0 + a, j0 + b) has weight
/// column_weight[a] * row_weight[b], the share of the truncated Gaussian centred on
/// (u, v) that falls in that pixel's box. Over the whole grid the weights sum to 1;
/// pixels outside the image are left out (their share is lost light).
struct PatternFootprint {
    static constexpr int kMaxTaps = 36;  // 2 (0.5 + 4 sigma) + 1 for sigma <= 4 px, rounded up
    int i0 = 0, j0 = 0;
    int columns = 0, rows = 0;
    std::array<double, kMaxTaps> column_weight{};
    std::array<double, kMaxTaps> row_weight{};
};
/// The footprint of `uv` (px) for a blur of `sigma_px` in (0, 4] on a width x height
/// image; empty (0 columns or rows) where nothing of the image reaches.
PatternFootprint pattern_footprint(double sigma_px, int width, int height, const Vec2d& uv);
/// The largest blur pattern_footprint supports, px.
inline constexpr double kMaxPsfSigmaPx = 4.0;

/// sum of pattern[j * width + i] over the footprint, weighted.
double footprint_value(const PatternFootprint& f, const std::vector<float>& pattern, int width);

}  // namespace depthsim::sim
