#include "sim/emitters.h"

#include "sim/distortion.h"
#include "sim/error.h"
#include "sim/sampling.h"
#include "sim/texture.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace depthsim::sim {

Spectrum emitted_radiance(const SceneDesc& desc, const Material& m,
                          const std::array<Vec2d, 2>& texcoords) {
    if (!m.emits()) return Spectrum::Zero();
    Vec3d rgb = m.emissive * m.emissive_strength;
    if (m.emissive_texture.valid()) {
        const TextureRef& ref = m.emissive_texture;
        rgb = rgb.cwiseProduct(
            sample_texture(desc.textures[ref.texture], ref, texcoords[ref.texcoord]).head<3>());
    }
    return make_spectrum(rgb.x(), rgb.y(), rgb.z(), m.emission_nir_w_m2_sr);
}

ProfileShortcut profile_shortcut(const EmissionProfile& profile) {
    ProfileShortcut out;
    if (profile.kind != EmissionProfile::Kind::kSpot) return out;
    // A margin far above the rounding of cos and acos (1 ulp, 2e-16 rad near 1 rad): from a
    // cosine at or above cos(inner - margin), acos gives an angle below inner; near the axis
    // (inner within 1e-6 rad of 0) or the back (outer within it of pi) the margin is not
    // large enough against the rounding of cos, and the shortcut is off.
    constexpr double kMargin = 1e-9;
    if (profile.inner_rad > 1e-6) out.one_at_or_above = std::cos(profile.inner_rad - kMargin);
    if (profile.outer_rad < kPi - 1e-6) {
        out.zero_at_or_below = std::cos(profile.outer_rad + kMargin);
    }
    return out;
}

double profile_value(const EmissionProfile& profile, const ProfileShortcut& shortcut,
                     double cos_theta) {
    if (cos_theta >= shortcut.one_at_or_above) return 1.0;
    if (cos_theta <= shortcut.zero_at_or_below) return 0.0;
    return profile_value(profile, cos_theta);
}

double profile_value(const EmissionProfile& profile, double cos_theta) {
    using Kind = EmissionProfile::Kind;
    switch (profile.kind) {
        case Kind::kIsotropic:
            return 1.0;
        case Kind::kCosinePower:
            return cos_theta > 0.0 ? std::pow(cos_theta, profile.exponent) : 0.0;
        case Kind::kSpot: {
            const double theta = std::acos(std::clamp(cos_theta, -1.0, 1.0));
            if (theta <= profile.inner_rad) return 1.0;
            if (theta >= profile.outer_rad) return 0.0;
            // Smoothstep from the outer edge (0) to the inner cone (1).
            const double t = (profile.outer_rad - theta) / (profile.outer_rad - profile.inner_rad);
            return t * t * (3.0 - 2.0 * t);
        }
        case Kind::kTable: {
            const double theta = std::acos(std::clamp(cos_theta, -1.0, 1.0));
            const auto& a = profile.table_angle_rad;
            const auto& v = profile.table_value;
            if (a.empty() || theta > a.back()) return 0.0;  // dark beyond the table
            const auto it = std::upper_bound(a.begin(), a.end(), theta);
            if (it == a.begin()) return v.front();
            if (it == a.end()) return v.back();
            const std::size_t k = static_cast<std::size_t>(it - a.begin());
            const double w = (theta - a[k - 1]) / (a[k] - a[k - 1]);
            return (1.0 - w) * v[k - 1] + w * v[k];
        }
    }
    return 0.0;
}

double profile_integral(const EmissionProfile& profile) {
    // dOmega = 2 pi d(cos theta): midpoint rule over cos theta in [-1, 1]. 2e5 steps
    // integrate a smoothstep or table edge to ~1e-9 relative.
    constexpr int kSteps = 200000;
    double sum = 0.0;
    for (int i = 0; i < kSteps; ++i) {
        const double c = -1.0 + (i + 0.5) * (2.0 / kSteps);
        sum += profile_value(profile, c);
    }
    return 2.0 * kPi * sum * (2.0 / kSteps);
}

namespace {

// Normal cumulative distribution.
double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// The truncation of the pixel blur, in standard deviations.
constexpr double kPsfTruncation = 4.0;

// Weights of the taps first .. first + count - 1 along one axis for a blur centred on
// `centre`: the truncated Gaussian's mass over [i - 0.5, i + 0.5], renormalised by the
// mass of the truncated Gaussian (Phi(4) - Phi(-4)), so the whole row sums to 1.
void axis_weights(double sigma_px, double centre, int first, int count, double* weight) {
    const double mass = normal_cdf(kPsfTruncation) - normal_cdf(-kPsfTruncation);
    for (int a = 0; a < count; ++a) {
        const double lo = std::max((first + a - 0.5 - centre) / sigma_px, -kPsfTruncation);
        const double hi = std::min((first + a + 0.5 - centre) / sigma_px, kPsfTruncation);
        weight[a] = hi > lo ? (normal_cdf(hi) - normal_cdf(lo)) / mass : 0.0;
    }
}

// Pixels of [0, size) that the blur of `centre` reaches: those whose box meets the
// open interval (centre - reach, centre + reach).
std::pair<int, int> axis_taps(double centre, double reach, int size) {
    const int first = std::max(0, static_cast<int>(std::floor(centre - reach)) + 1);
    const int last = std::min(size - 1, static_cast<int>(std::ceil(centre + reach)) - 1);
    return {first, std::max(0, last - first + 1)};
}

}  // namespace

PatternFootprint pattern_footprint(double sigma_px, int width, int height, const Vec2d& uv) {
    DS_CHECK(sigma_px > 0.0 && sigma_px <= kMaxPsfSigmaPx, "psf sigma {} px", sigma_px);
    const double reach = 0.5 + kPsfTruncation * sigma_px;
    PatternFootprint f;
    if (!(std::fabs(uv.x()) < 1e9 && std::fabs(uv.y()) < 1e9)) return f;
    const auto [i0, columns] = axis_taps(uv.x(), reach, width);
    const auto [j0, rows] = axis_taps(uv.y(), reach, height);
    DS_CHECK(columns <= PatternFootprint::kMaxTaps && rows <= PatternFootprint::kMaxTaps,
             "{} x {} taps", columns, rows);
    f.i0 = i0;
    f.j0 = j0;
    f.columns = columns;
    f.rows = rows;
    axis_weights(sigma_px, uv.x(), i0, columns, f.column_weight.data());
    axis_weights(sigma_px, uv.y(), j0, rows, f.row_weight.data());
    return f;
}

double footprint_value(const PatternFootprint& f, const std::vector<float>& pattern, int width) {
    double sum = 0.0;
    for (int b = 0; b < f.rows; ++b) {
        const float* row = pattern.data() + static_cast<std::size_t>(f.j0 + b) * width + f.i0;
        double row_sum = 0.0;
        for (int a = 0; a < f.columns; ++a) row_sum += f.column_weight[a] * row[a];
        sum += f.row_weight[b] * row_sum;
    }
    return sum;
}

std::optional<ProjectorPixel> projector_pixel(const ProjectorLight& light, const Vec3d& d) {
    if (!(d.z() > 0.0) || !light.lens) return std::nullopt;
    const CameraModel& lens = *light.lens;
    const auto uv = lens.project(d);
    if (!uv) return std::nullopt;
    // Pixel (i, j) covers [i - 0.5, i + 0.5) x [j - 0.5, j + 0.5); a blur reaches
    // 0.5 + 4 sigma from the point it is centred on.
    const double reach = light.psf_sigma_px > 0.0 ? kPsfTruncation * light.psf_sigma_px : 0.0;
    double i = std::floor(uv->x() + 0.5);
    double j = std::floor(uv->y() + 0.5);
    if (!(uv->x() >= -0.5 - reach && uv->y() >= -0.5 - reach &&
          uv->x() < lens.width() - 0.5 + reach && uv->y() < lens.height() - 0.5 + reach)) {
        return std::nullopt;
    }
    if (reach == 0.0 && (i < 0 || j < 0 || i >= lens.width() || j >= lens.height())) {
        return std::nullopt;  // the exact border of a box-pixel image
    }
    i = std::clamp(i, 0.0, lens.width() - 1.0);
    j = std::clamp(j, 0.0, lens.height() - 1.0);
    // |d(u, v) / d(omega)| = fx fy |det J_distortion| / cos^3(theta): the solid angle
    // of a pixel shrinks as 1/density, so each pixel sends its power into its own
    // solid angle wherever it points.
    const double cos_theta = d.z() / d.norm();
    Eigen::Matrix2d jacobian;
    distort(lens.distortion(), Vec2d(d.x() / d.z(), d.y() / d.z()), jacobian);
    ProjectorPixel out;
    out.index = static_cast<std::int64_t>(j) * lens.width() + static_cast<std::int64_t>(i);
    out.uv = *uv;
    out.density_px_sr = lens.intrinsics().fx * lens.intrinsics().fy *
                        std::fabs(jacobian.determinant()) / (cos_theta * cos_theta * cos_theta);
    return out;
}

namespace {

// Intensity (W/sr per band) of `light` from pattern pixel `pixel` in its direction
// (with a pixel blur, of the blurred pattern at the pixel's image point).
Spectrum pixel_intensity(const ProjectorLight& light, const ProjectorPixel& pixel) {
    const double value =
        light.psf_sigma_px > 0.0
            ? footprint_value(pattern_footprint(light.psf_sigma_px, light.lens->width(),
                                                light.lens->height(), pixel.uv),
                              light.pattern, light.lens->width())
            : light.pattern[static_cast<std::size_t>(pixel.index)];
    if (value <= 0.0) return Spectrum::Zero();
    const double pixels = static_cast<double>(light.lens->width()) * light.lens->height();
    return light.power_w * (value / pixels * pixel.density_px_sr);
}

}  // namespace

Spectrum projector_intensity(const ProjectorLight& light, const Vec3d& out) {
    const Vec3d d = light.world_from_projector.linear().transpose() * out;
    const auto pixel = projector_pixel(light, d);
    return pixel ? pixel_intensity(light, *pixel) : Spectrum::Zero();
}

Emitters::Emitters(const SceneDesc& desc, std::span<const Affine3d> world_from_object,
                   std::span<const Prototype* const> prototypes)
    : m_desc(desc) {
    bool ambient = false;
    m_profile_integral.assign(desc.lights.size(), 0.0);
    m_profile_shortcut.assign(desc.lights.size(), ProfileShortcut{});
    for (std::size_t i = 0; i < desc.lights.size(); ++i) {
        const Light& light = desc.lights[i];
        if (const auto* point = std::get_if<PointLight>(&light)) {
            m_profile_integral[i] = profile_integral(point->profile);
            m_profile_shortcut[i] = profile_shortcut(point->profile);
            DS_CHECK(m_profile_integral[i] > 0.0, "light {} has an empty emission profile", i);
            m_strategies.push_back({Kind::kPoint, i});
        } else if (std::holds_alternative<DirectionalLight>(light)) {
            m_strategies.push_back({Kind::kDirectional, i});
        } else if (const auto* env = std::get_if<AmbientLight>(&light)) {
            m_environment += env->radiance_w_m2_sr;
            if (!ambient) m_strategies.push_back({Kind::kAmbient, i});
            ambient = true;
        } else {
            m_strategies.push_back({Kind::kProjector, i});
        }
    }
    collect_triangles(world_from_object, prototypes);
    if (!m_triangles.empty()) m_strategies.push_back({Kind::kArea, 0});
    m_emissive_materials = std::any_of(desc.materials.begin(), desc.materials.end(),
                                       [](const Material& m) { return m.emits(); });
}

void Emitters::collect_triangles(std::span<const Affine3d> world_from_object,
                                 std::span<const Prototype* const> prototypes) {
    DS_CHECK(world_from_object.empty() || world_from_object.size() == m_desc.instances.size(),
             "{} transforms for {} instances", world_from_object.size(), m_desc.instances.size());
    DS_CHECK(prototypes.empty() || prototypes.size() == m_desc.prototypes.size(),
             "{} prototypes for {}", prototypes.size(), m_desc.prototypes.size());
    std::vector<double> weights;
    for (std::size_t i = 0; i < m_desc.instances.size(); ++i) {
        const Instance& instance = m_desc.instances[i];
        const Prototype& prototype = prototypes.empty() ? m_desc.prototypes[instance.prototype]
                                                        : *prototypes[instance.prototype];
        const Affine3d& placement =
            world_from_object.empty() ? instance.world_from_object : world_from_object[i];
        for (std::size_t g = 0; g < prototype.geometries.size(); ++g) {
            const auto* mesh = std::get_if<TriangleMesh>(&prototype.geometries[g]);
            if (mesh == nullptr) continue;  // emissive spheres are found by BSDF sampling only
            const Material& material = m_desc.materials[mesh->material];
            if (!material.emits()) continue;
            // Selection by power, ignoring textures: factor x strength, all bands.
            const Vec3d rgb = material.emissive * material.emissive_strength;
            const Spectrum peak =
                make_spectrum(rgb.x(), rgb.y(), rgb.z(), material.emission_nir_w_m2_sr);
            for (std::size_t t = 0; t < mesh->triangles.size(); ++t) {
                const auto& tri = mesh->triangles[t];
                EmissiveTriangle e;
                e.instance = static_cast<std::uint32_t>(i);
                e.geometry = static_cast<std::uint32_t>(g);
                e.primitive = static_cast<std::uint32_t>(t);
                e.p0 = placement * mesh->positions[tri[0]].cast<double>();
                e.e1 = placement * mesh->positions[tri[1]].cast<double>() - e.p0;
                e.e2 = placement * mesh->positions[tri[2]].cast<double>() - e.p0;
                const Vec3d cross = e.e1.cross(e.e2);
                e.area_m2 = 0.5 * cross.norm();
                if (!(e.area_m2 > 0.0)) continue;
                e.normal = cross.normalized();
                m_triangle_index[{e.instance, e.geometry, e.primitive}] =
                    static_cast<std::uint32_t>(m_triangles.size());
                m_triangles.push_back(e);
                weights.push_back(e.area_m2 * peak.mean());
            }
        }
    }
    double total = 0.0;
    for (double w : weights) total += w;
    for (double w : weights) {
        m_triangle_prob.push_back(w / total);
        m_triangle_cdf.push_back((m_triangle_cdf.empty() ? 0.0 : m_triangle_cdf.back()) +
                                 w / total);
    }
    if (!m_triangle_cdf.empty()) m_triangle_cdf.back() = 1.0;
}

Spectrum Emitters::intensity(std::size_t light_index, const Vec3d& out) const {
    const auto& light = std::get<PointLight>(m_desc.lights[light_index]);
    return light.power_w * (profile_value(light.profile, m_profile_shortcut[light_index],
                                          out.dot(light.profile.axis)) /
                            m_profile_integral[light_index]);
}

int Emitters::strategy_source(int index) const {
    const Strategy& s = m_strategies[static_cast<std::size_t>(index)];
    switch (s.kind) {
        case Kind::kAmbient:
            return -1;  // kSourceEnvironment
        case Kind::kArea:
            return -2;  // kSourceSurface
        default:
            return static_cast<int>(s.light);
    }
}

int Emitters::sample_dimensions(int index) const {
    const Strategy& s = m_strategies[static_cast<std::size_t>(index)];
    switch (s.kind) {
        case Kind::kProjector:
            return std::get<ProjectorLight>(m_desc.lights[s.light]).aperture_diameter_m > 0.0 ? 2
                                                                                              : 0;
        case Kind::kAmbient:
            return 2;
        case Kind::kArea:
            return 3;
        default:
            return 0;
    }
}

double Emitters::environment_pdf(const Vec3d& n, const Vec3d& dir) const {
    return has_environment() ? cosine_hemisphere_pdf(n.dot(dir)) : 0.0;
}

std::optional<LightSample> Emitters::sample(int index, const Vec3d& p, const Vec3d& n, double u1,
                                            double u2, double u3) const {
    const Strategy& s = m_strategies[static_cast<std::size_t>(index)];
    LightSample out;
    switch (s.kind) {
        case Kind::kPoint: {
            const Vec3d to = std::get<PointLight>(m_desc.lights[s.light]).position_m - p;
            out.distance = to.norm();
            if (!(out.distance > 0.0)) return std::nullopt;
            out.wi = to / out.distance;
            // Inverse-square law: E = I / d^2 on a surface facing the emitter.
            out.radiance = this->intensity(s.light, -out.wi) / (out.distance * out.distance);
            break;
        }
        case Kind::kProjector:
            return sample_projector(std::get<ProjectorLight>(m_desc.lights[s.light]), p, u1, u2);
        case Kind::kDirectional: {
            const auto& sun = std::get<DirectionalLight>(m_desc.lights[s.light]);
            out.wi = -sun.direction;
            out.radiance = sun.irradiance_w_m2;
            break;
        }
        case Kind::kAmbient: {
            const Frame3 frame(n);
            out.wi = frame.to_world(sample_cosine_hemisphere(u1, u2));
            out.pdf = cosine_hemisphere_pdf(n.dot(out.wi));
            if (!(out.pdf > 0.0)) return std::nullopt;
            out.radiance = m_environment;
            out.delta = false;
            break;
        }
        case Kind::kArea:
            return sample_area(p, u1, u2, u3);
    }
    if (out.radiance.maxCoeff() <= 0.0) return std::nullopt;
    return out;
}

std::optional<LightSample> Emitters::sample_projector(const ProjectorLight& light, const Vec3d& p,
                                                      double u1, double u2) const {
    LightSample out;
    std::optional<ProjectorPixel> pixel;
    if (!(light.aperture_diameter_m > 0.0)) {
        const Vec3d to = Vec3d(light.world_from_projector.translation()) - p;
        out.distance = to.norm();
        if (!(out.distance > 0.0)) return std::nullopt;
        out.wi = to / out.distance;
        pixel = projector_pixel(light, light.world_from_projector.linear().transpose() * -out.wi);
    } else {
        // Thin lens (sim/scene_desc.h): the light through aperture point a toward x
        // comes from the pixel of the line's focus-plane point f = a + (x - a) s / x_z;
        // its direction from the centre is f / s = a / s + (x - a) / x_z (s = inf:
        // parallel to x - a). The intensity is the pinhole's toward f, which keeps each
        // pixel's power to first order in aperture / distance.
        const Vec3d x = light.world_from_projector.inverse() * p;
        if (!(x.z() > 0.0)) return std::nullopt;
        const Vec2d disc = sample_concentric_disc(u1, u2) * (0.5 * light.aperture_diameter_m);
        const Vec3d a(disc.x(), disc.y(), 0.0);
        const Vec3d to = light.world_from_projector * a - p;
        out.distance = to.norm();
        if (!(out.distance > 0.0)) return std::nullopt;
        out.wi = to / out.distance;
        pixel = projector_pixel(light, a / light.focus_distance_m + (x - a) / x.z());
    }
    if (!pixel) return std::nullopt;
    // Inverse-square law: E = I / d^2 on a surface facing the emitter.
    out.radiance = pixel_intensity(light, *pixel) / (out.distance * out.distance);
    out.emitter_pixel = pixel->index;
    out.emitter_uv = pixel->uv;
    if (out.radiance.maxCoeff() <= 0.0) return std::nullopt;
    return out;
}

std::optional<LightSample> Emitters::sample_area(const Vec3d& p, double u1, double u2,
                                                 double u3) const {
    const std::size_t k =
        std::min<std::size_t>(static_cast<std::size_t>(std::upper_bound(m_triangle_cdf.begin(),
                                                                        m_triangle_cdf.end(), u3) -
                                                       m_triangle_cdf.begin()),
                              m_triangles.size() - 1);
    const EmissiveTriangle& t = m_triangles[k];
    const Vec2d b = sample_uniform_triangle(u1, u2);
    const Vec3d q = t.p0 + b.x() * t.e1 + b.y() * t.e2;
    const Vec3d to = q - p;
    LightSample out;
    out.distance = to.norm();
    if (!(out.distance > 0.0)) return std::nullopt;
    out.wi = to / out.distance;
    const double cos_light = std::fabs(t.normal.dot(out.wi));
    if (!(cos_light > 1e-12)) return std::nullopt;
    // Area density converted to solid angle: p_A d^2 / |cos| (both sides emit).
    out.pdf = m_triangle_prob[k] / t.area_m2 * out.distance * out.distance / cos_light;
    out.delta = false;
    const Instance& instance = m_desc.instances[t.instance];
    const auto& mesh =
        std::get<TriangleMesh>(m_desc.prototypes[instance.prototype].geometries[t.geometry]);
    const auto& tri = mesh.triangles[t.primitive];
    std::array<Vec2d, 2> texcoords;
    for (int s = 0; s < 2; ++s) {
        const auto& uv = mesh.texcoords[s];
        texcoords[s] = uv.empty() ? Vec2d::Constant(std::numeric_limits<double>::quiet_NaN())
                                  : Vec2d((1.0 - b.x() - b.y()) * uv[tri[0]].cast<double>() +
                                          b.x() * uv[tri[1]].cast<double>() +
                                          b.y() * uv[tri[2]].cast<double>());
    }
    out.radiance = emitted_radiance(m_desc, m_desc.materials[mesh.material], texcoords);
    if (out.radiance.maxCoeff() <= 0.0) return std::nullopt;
    return out;
}

double Emitters::area_pdf(std::uint32_t instance, std::uint32_t geometry, std::uint32_t primitive,
                          double distance, double cos_light) const {
    const auto it = m_triangle_index.find({instance, geometry, primitive});
    if (it == m_triangle_index.end() || !(cos_light > 1e-12)) return 0.0;
    const EmissiveTriangle& t = m_triangles[it->second];
    return m_triangle_prob[it->second] / t.area_m2 * distance * distance / cos_light;
}

}  // namespace depthsim::sim
