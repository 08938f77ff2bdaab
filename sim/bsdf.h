#pragma once
// The BSDF of the path tracer: evaluation, importance sampling and sampling density
// of the surface reflection models, per spectral band. Reflection only (no
// transmission); surfaces are two-sided. The kGltf model is the glTF 2.0
// metallic-roughness BRDF with an energy-conserving diffuse lobe (sim/bsdf.cpp).

#include "sim/math.h"
#include "sim/sampling.h"
#include "sim/spectrum.h"

#include <optional>

namespace depthsim::sim {

/// Which reflection model a surface uses.
enum class SurfaceModel { kGltf, kLambertian, kMirror, kAbsorber };

/// The parameters of one surface point's reflection model.
struct BsdfParams {
    SurfaceModel model = SurfaceModel::kGltf;
    Spectrum base_color = Spectrum::Ones();  // per band: glTF base colour (R,G,B) + NIR reflectance
    double metallic = 0.0;                   // [0,1], kGltf only
    double roughness = 1.0;                  // [0,1] perceptual, alpha = roughness^2, kGltf only
};

/// One direction drawn by Bsdf::sample() with its Monte Carlo weight.
struct BsdfSample {
    Vec3d wi;          // world, unit
    Spectrum weight;   // f * |n_s . wi| / pdf; for a delta lobe the reflectance
    double pdf = 0.0;  // solid-angle density of wi (0 for delta lobes)
    bool delta = false;
};

/// Smallest GGX alpha, so that roughness 0 stays a finite near-mirror lobe.
inline constexpr double kGgxMinAlpha = 1e-3;

/// GGX alpha of a glTF perceptual roughness: roughness^2, at least kGgxMinAlpha.
double ggx_alpha(double roughness);
/// GGX (Trowbridge–Reitz) normal distribution D (1/sr) of microfacet normals at
/// cos_theta_h from the macro normal; D(h) (n.h) integrates to 1 over the hemisphere.
double ggx_distribution(double alpha, double cos_theta_h);
/// Smith masking G1 (unitless, in [0,1]) of GGX for a direction at cos_theta > 0 from
/// the normal.
double ggx_smith_g1(double alpha, double cos_theta);
/// A microfacet normal (local frame, z = macro normal) drawn from the normals visible
/// from `wo_local` (z > 0) with density G1(wo) max(0, wo.h) D(h) / wo.z (Heitz 2018).
Vec3d ggx_sample_visible_normal(const Vec3d& wo_local, double alpha, double u1, double u2);

/// A BSDF at one surface point: normals are unit, world frame, and face the side the
/// ray came from (surfaces are two-sided). It remembers the terms of the last
/// outgoing direction it was asked about (a path vertex asks about one), so one
/// Bsdf must not be shared between threads.
class Bsdf {
  public:
    /// Builds the BSDF of `params` with unit world-frame normals facing the viewer.
    Bsdf(const BsdfParams& params, const Vec3d& shading_normal, const Vec3d& geometric_normal);

    /// f(wo, wi) in 1/sr per band for unit world directions pointing away from the
    /// surface; 0 for delta lobes and for directions below either normal's hemisphere.
    Spectrum eval(const Vec3d& wo, const Vec3d& wi) const;
    /// Solid-angle density (1/sr) with which sample(wo, ...) returns wi; 0 for delta lobes.
    double pdf(const Vec3d& wo, const Vec3d& wi) const;
    /// eval() and pdf() together, sharing their common terms; writes the density to `pdf`.
    /// The values are eval()'s and pdf()'s to the bit, so a caller that needs no density
    /// (a delta light's sample) calls eval() and skips its terms.
    Spectrum eval(const Vec3d& wo, const Vec3d& wi, double& pdf) const;
    /// Draws wi for view direction wo from uniform numbers in [0,1): u_lobe picks the
    /// lobe, (u1, u2) the direction; nullopt if the draw falls below the surface.
    std::optional<BsdfSample> sample(const Vec3d& wo, double u_lobe, double u1, double u2) const;
    /// True if the only lobe is a delta (kMirror): eval() and pdf() are then always 0.
    bool is_delta() const { return m_params.model == SurfaceModel::kMirror; }
    /// True if the surface reflects nothing (kAbsorber).
    bool is_black() const { return m_params.model == SurfaceModel::kAbsorber; }

  private:
    // Terms that depend on the outgoing direction only: the albedo for eval(), and the
    // sampling terms for densities and draws, computed when first asked for (a light sample
    // of a delta light needs no density).
    struct Outgoing {
        double cos_o = -1.0;      // n_s . wo they were computed for
        double albedo = 0.0;      // E(cos_o) of the dielectric specular lobe
        bool sampling = false;    // g1 and p_specular are computed for cos_o
        double g1 = 0.0;          // Smith G1(wo)
        double p_specular = 0.0;  // lobe-selection probability
    };
    const Outgoing& outgoing(double cos_o) const;
    const Outgoing& outgoing_sampling(double cos_o) const;
    // eval() with the density where `pdf` is not null.
    Spectrum eval_with(const Vec3d& wo, const Vec3d& wi, double* pdf) const;

    bool above_geometry(const Vec3d& w) const { return m_ng.dot(w) > 0.0; }
    bool above_shading(const Vec3d& w) const { return m_ns.dot(w) > 0.0; }
    Spectrum eval_gltf(const Vec3d& wo, const Vec3d& wi, double* pdf) const;
    double pdf_gltf(const Vec3d& wo, const Vec3d& wi) const;
    double specular_probability(double cos_o, double albedo_o) const;
    std::optional<BsdfSample> sample_gltf(const Vec3d& wo, double u_lobe, double u1,
                                          double u2) const;
    std::optional<BsdfSample> sample_lambertian(const Vec3d& wo, double u1, double u2) const;
    std::optional<BsdfSample> sample_mirror(const Vec3d& wo) const;

    BsdfParams m_params;
    Vec3d m_ns;
    Vec3d m_ng;
    Frame3 m_frame;           // z = shading normal
    double m_alpha;           // GGX alpha (kGltf)
    Spectrum m_f0;            // normal-incidence Fresnel reflectance (kGltf)
    double m_albedo_average;  // E_avg of the dielectric specular lobe (kGltf)
    mutable Outgoing m_outgoing;
};

}  // namespace depthsim::sim
