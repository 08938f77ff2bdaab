#include "sim/bsdf.h"

#include "sim/error.h"
#include "sim/specular_albedo.h"

#include <algorithm>
#include <cmath>

namespace depthsim::sim {

namespace {

// Lobe-selection probabilities are kept in [kMinLobeProbability, 1 - kMinLobeProbability]
// when both lobes reflect: a defensive mixture (Hesterberg 1995) that bounds the
// weight f cos / pdf where the albedo estimate behind the choice is poor (it uses
// F(n.wo) for F(h.wo) and ignores masking).
constexpr double kMinLobeProbability = 0.1;

// |n| of a "unit" normal may be off by float interpolation and renormalisation.
constexpr double kUnitTolerance = 1e-6;

// x^5 by multiplication; std::pow(x, 5.0) is a libm call.
double pow5(double x) {
    const double x2 = x * x;
    return x2 * x2 * x;
}

}  // namespace

double ggx_alpha(double roughness) { return std::max(roughness * roughness, kGgxMinAlpha); }

// Trowbridge & Reitz 1975 / Walter et al. 2007, eq. 33. Its 1 - cos^2 cancels near the
// peak: a relative error ~1e-16 / alpha^2 there, harmless.
double ggx_distribution(double alpha, double cos_theta_h) {
    if (cos_theta_h < 0.0) return 0.0;  // no microfacet faces into the surface
    const double a2 = alpha * alpha;
    const double d_denom = cos_theta_h * cos_theta_h * (a2 - 1.0) + 1.0;
    return a2 / (kPi * d_denom * d_denom);
}

// G1 = 1 / (1 + Lambda) with GGX's Lambda = (sqrt(1 + alpha^2 tan^2 theta) - 1) / 2
// (Heitz 2014, "Understanding the Masking-Shadowing Function", JCGT 3(2)), multiplied
// through by cos theta.
double ggx_smith_g1(double alpha, double cos_theta) {
    const double a2 = alpha * alpha;
    return 2.0 * cos_theta / (cos_theta + std::sqrt(a2 + (1.0 - a2) * cos_theta * cos_theta));
}

// Heitz 2018, "Sampling the GGX Distribution of Visible Normals", JCGT 7(4); the steps
// are that paper's sections.
Vec3d ggx_sample_visible_normal(const Vec3d& wo_local, double alpha, double u1, double u2) {
    // Section 3.2: stretch the view direction into the hemisphere (alpha = 1) configuration.
    const Vec3d vh = Vec3d(alpha * wo_local.x(), alpha * wo_local.y(), wo_local.z()).normalized();
    // Section 4.1: a basis around vh; any t1 will do at normal incidence.
    const double len2 = vh.x() * vh.x() + vh.y() * vh.y();
    const Vec3d t1 =
        len2 > 0.0 ? Vec3d(-vh.y(), vh.x(), 0.0) / std::sqrt(len2) : Vec3d(1.0, 0.0, 0.0);
    const Vec3d t2 = vh.cross(t1);
    // Section 4.2: a uniform point on the projected hemisphere: a disc whose lower half
    // is squashed by the factor s.
    const double r = std::sqrt(u1);
    const double phi = 2.0 * kPi * u2;
    const double p1 = r * std::cos(phi);
    const double s = 0.5 * (1.0 + vh.z());
    const double p2 = (1.0 - s) * std::sqrt(std::max(0.0, 1.0 - p1 * p1)) + s * r * std::sin(phi);
    // Section 4.3: lift onto the hemisphere; section 3.4: unstretch the normal.
    const Vec3d nh = p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
    return Vec3d(alpha * nh.x(), alpha * nh.y(), std::max(0.0, nh.z())).normalized();
}

Bsdf::Bsdf(const BsdfParams& params, const Vec3d& shading_normal, const Vec3d& geometric_normal)
    : m_params(params),
      m_ns(shading_normal),
      m_ng(geometric_normal),
      m_frame(shading_normal),
      m_alpha(ggx_alpha(params.roughness)),
      m_f0(Spectrum::Constant(0.04) * (1.0 - params.metallic) +
           params.base_color * params.metallic),
      m_albedo_average(
          params.model == SurfaceModel::kGltf ? dielectric_specular_albedo_average(m_alpha) : 0.0) {
    DS_CHECK(std::abs(m_ns.norm() - 1.0) < kUnitTolerance, "shading normal |n| = {}", m_ns.norm());
    DS_CHECK(std::abs(m_ng.norm() - 1.0) < kUnitTolerance, "geometric normal |n| = {}",
             m_ng.norm());
    DS_CHECK(params.metallic >= 0.0 && params.metallic <= 1.0, "metallic = {}", params.metallic);
    DS_CHECK(params.roughness >= 0.0 && params.roughness <= 1.0, "roughness = {}",
             params.roughness);
}

Spectrum Bsdf::eval(const Vec3d& wo, const Vec3d& wi) const { return eval_with(wo, wi, nullptr); }

Spectrum Bsdf::eval(const Vec3d& wo, const Vec3d& wi, double& pdf) const {
    return eval_with(wo, wi, &pdf);
}

Spectrum Bsdf::eval_with(const Vec3d& wo, const Vec3d& wi, double* pdf) const {
    if (pdf != nullptr) *pdf = 0.0;
    const bool leaks =
        !above_geometry(wo) || !above_geometry(wi) || !above_shading(wo) || !above_shading(wi);
    if (leaks) return Spectrum::Zero();
    switch (m_params.model) {
        case SurfaceModel::kGltf:
            return eval_gltf(wo, wi, pdf);
        case SurfaceModel::kLambertian:
            if (pdf != nullptr) *pdf = cosine_hemisphere_pdf(m_ns.dot(wi));
            return m_params.base_color / kPi;
        case SurfaceModel::kMirror:
        case SurfaceModel::kAbsorber:
            break;
    }
    return Spectrum::Zero();
}

const Bsdf::Outgoing& Bsdf::outgoing(double cos_o) const {
    if (cos_o != m_outgoing.cos_o) {
        m_outgoing.cos_o = cos_o;
        m_outgoing.albedo = dielectric_specular_albedo(cos_o, m_alpha);
        m_outgoing.sampling = false;
    }
    return m_outgoing;
}

const Bsdf::Outgoing& Bsdf::outgoing_sampling(double cos_o) const {
    outgoing(cos_o);
    if (!m_outgoing.sampling) {
        m_outgoing.sampling = true;
        m_outgoing.g1 = ggx_smith_g1(m_alpha, cos_o);
        m_outgoing.p_specular = specular_probability(cos_o, m_outgoing.albedo);
    }
    return m_outgoing;
}

double Bsdf::pdf(const Vec3d& wo, const Vec3d& wi) const {
    const bool leaks =
        !above_geometry(wo) || !above_geometry(wi) || !above_shading(wo) || !above_shading(wi);
    if (leaks) return 0.0;
    switch (m_params.model) {
        case SurfaceModel::kGltf:
            return pdf_gltf(wo, wi);
        case SurfaceModel::kLambertian:
            return cosine_hemisphere_pdf(m_ns.dot(wi));
        case SurfaceModel::kMirror:
        case SurfaceModel::kAbsorber:
            break;
    }
    return 0.0;
}

std::optional<BsdfSample> Bsdf::sample(const Vec3d& wo, double u_lobe, double u1, double u2) const {
    switch (m_params.model) {
        case SurfaceModel::kGltf:
            return sample_gltf(wo, u_lobe, u1, u2);
        case SurfaceModel::kLambertian:
            return sample_lambertian(wo, u1, u2);
        case SurfaceModel::kMirror:
            return sample_mirror(wo);
        case SurfaceModel::kAbsorber:
            break;
    }
    return std::nullopt;
}

// The glTF 2.0 metallic-roughness BRDF (spec, Appendix B), with an energy-conserving
// diffuse lobe. Specular: F D V with F0 = mix(0.04, base, metallic), exactly as the
// spec. Diffuse: the spec's (1 - F(v.h)) base / pi lets the sum exceed 1 at grazing
// angles (up to 1.8 at 89 degrees for a smooth white dielectric); instead the
// diffuse lobe gets what the dielectric specular lobe leaves, reciprocally (Kulla &
// Conty 2017): (1 - metallic) base (1 - E(mu_o)) (1 - E(mu_i)) / (pi (1 - E_avg)).
// A white dielectric then reflects exactly 1 at every angle; metals keep GGX's
// single-scattering loss at high roughness.
Spectrum Bsdf::eval_gltf(const Vec3d& wo, const Vec3d& wi, double* pdf) const {
    const double n_dot_l = m_ns.dot(wi);
    const double n_dot_v = m_ns.dot(wo);
    const Vec3d h = (wi + wo).normalized();
    const double n_dot_h = std::max(m_ns.dot(h), 0.0);
    const double v_dot_h = std::max(wo.dot(h), 0.0);
    const Outgoing& out = outgoing(n_dot_v);

    const double a2 = m_alpha * m_alpha;
    const double distribution = ggx_distribution(m_alpha, n_dot_h);
    // Height-correlated Smith G2 divided by 4 (n.l)(n.v) (Heitz 2014, eq. 99).
    const double visibility = 0.5 / (n_dot_l * std::sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2) +
                                     n_dot_v * std::sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2));
    if (pdf != nullptr) {
        // As pdf_gltf(), from the terms already at hand.
        outgoing_sampling(n_dot_v);
        const double pdf_specular = out.g1 * distribution / (4.0 * n_dot_v);
        *pdf =
            out.p_specular * pdf_specular + (1.0 - out.p_specular) * cosine_hemisphere_pdf(n_dot_l);
    }

    const double schlick = pow5(1.0 - v_dot_h);  // std::pow costs ~60 ns; differs by an ulp
    const Spectrum fresnel = m_f0 + (Spectrum::Ones() - m_f0) * schlick;
    const Spectrum specular = fresnel * (distribution * visibility);
    if (m_params.metallic >= 1.0) return specular;
    const double coupling = (1.0 - out.albedo) *
                            (1.0 - dielectric_specular_albedo(n_dot_l, m_alpha)) /
                            (kPi * (1.0 - m_albedo_average));
    return specular + m_params.base_color * ((1.0 - m_params.metallic) * coupling);
}

// The mixture density of sample_gltf(): p_s * pdf_vndf + (1 - p_s) * cos / pi, where the
// VNDF lobe's density of wi is D_wo(h) / (4 wo.h) = G1(wo) D(h) / (4 n.wo) (Heitz 2018,
// eqs. 3 and 17, with the reflection Jacobian of Walter et al. 2007, eq. 14).
double Bsdf::pdf_gltf(const Vec3d& wo, const Vec3d& wi) const {
    const double cos_o = m_ns.dot(wo);
    const Outgoing& out = outgoing_sampling(cos_o);
    const Vec3d h = (wi + wo).normalized();
    const double n_dot_h = std::max(m_ns.dot(h), 0.0);
    const double pdf_specular = out.g1 * ggx_distribution(m_alpha, n_dot_h) / (4.0 * cos_o);
    const double pdf_diffuse = cosine_hemisphere_pdf(m_ns.dot(wi));
    return out.p_specular * pdf_specular + (1.0 - out.p_specular) * pdf_diffuse;
}

// Probability of sampling the specular lobe: its share of the two lobes' albedo
// estimates at wo, averaged over the bands (one choice serves all four). The specular
// lobe reflects about F (Schlick at n.wo; masking ignored), the diffuse lobe
// (1 - metallic) base (1 - E(mu_o)).
double Bsdf::specular_probability(double cos_o, double albedo_o) const {
    const double schlick = pow5(1.0 - cos_o);
    const Spectrum fresnel = m_f0 + (Spectrum::Ones() - m_f0) * schlick;
    const double specular = fresnel.mean();
    const double diffuse =
        (1.0 - m_params.metallic) * m_params.base_color.mean() * (1.0 - albedo_o);
    if (diffuse <= 0.0) return 1.0;
    if (specular <= 0.0) return 0.0;
    return std::clamp(specular / (specular + diffuse), kMinLobeProbability,
                      1.0 - kMinLobeProbability);
}

std::optional<BsdfSample> Bsdf::sample_gltf(const Vec3d& wo, double u_lobe, double u1,
                                            double u2) const {
    if (!above_geometry(wo) || !above_shading(wo)) return std::nullopt;
    Vec3d wi;
    if (u_lobe < outgoing_sampling(m_ns.dot(wo)).p_specular) {
        const Vec3d h =
            m_frame.to_world(ggx_sample_visible_normal(m_frame.to_local(wo), m_alpha, u1, u2));
        wi = (2.0 * wo.dot(h) * h - wo).normalized();
    } else {
        wi = m_frame.to_world(sample_cosine_hemisphere(u1, u2)).normalized();
    }
    // A reflected microfacet direction may point below the surface (then the path
    // ends: the VNDF lobe's density over the sphere is 1, over the hemisphere less).
    if (!above_geometry(wi) || !above_shading(wi)) return std::nullopt;
    double pdf = 0.0;
    const Spectrum f = eval_gltf(wo, wi, &pdf);
    if (!(pdf > 0.0)) return std::nullopt;
    return BsdfSample{wi, f * (m_ns.dot(wi) / pdf), pdf, false};
}

std::optional<BsdfSample> Bsdf::sample_lambertian(const Vec3d& wo, double u1, double u2) const {
    if (!above_geometry(wo) || !above_shading(wo)) return std::nullopt;
    const Vec3d wi = m_frame.to_world(sample_cosine_hemisphere(u1, u2)).normalized();
    if (!above_geometry(wi) || !above_shading(wi)) return std::nullopt;
    // f cos / pdf = (base / pi) cos / (cos / pi) = base exactly: no rounding, so a
    // white surface conserves energy to the bit.
    return BsdfSample{wi, m_params.base_color, cosine_hemisphere_pdf(m_ns.dot(wi)), false};
}

// Reflection about the shading normal; only the geometric hemisphere limits it (a wo
// below the shading hemisphere reflects below the geometric one when n_s.n_g > 0).
std::optional<BsdfSample> Bsdf::sample_mirror(const Vec3d& wo) const {
    if (!above_geometry(wo)) return std::nullopt;
    const Vec3d wi = 2.0 * m_ns.dot(wo) * m_ns - wo;
    if (!above_geometry(wi)) return std::nullopt;
    return BsdfSample{wi, m_params.base_color, 0.0, true};
}

}  // namespace depthsim::sim
