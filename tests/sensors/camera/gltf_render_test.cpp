// The Khronos sample models of tests/data/gltf imported and rendered through a
// distorted camera: every rendered point lies inside the world-space box that the
// glTF file's own accessor bounds and node transforms give (read here from the JSON,
// independently of the importer); the three encodings of the Box render the same
// bytes; the Avocado's base-colour texture shows in the image.

#include "scenes/gltf_import.h"
#include "sensors/camera/camera_image.h"
#include "sensors/camera/ground_truth_render.h"
#include "sensors/camera/lens.h"
#include "sim/camera_model.h"
#include "sim/frame.h"
#include "sim/pose.h"
#include "sim/scene.h"
#include "sim/scene_desc.h"
#include "tests/support/gltf_reference.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace depthsim::sensors {
namespace {

namespace fs = std::filesystem;
using depthsim::testing::Aabb;
using depthsim::testing::data_path;
using sim::Vec3d;

constexpr int kWidth = 160;
constexpr int kHeight = 120;

// A placement that is not axis-aligned, so a transform applied in the wrong order or
// not at all moves the model out of the expected box: rotation of 0.8 rad about
// (1, 2, -1), uniform scale 1.7, offset.
sim::Affine3d asset_placement() {
    sim::Affine3d world_from_asset = sim::Affine3d::Identity();
    world_from_asset.translate(Vec3d(0.3, -1.2, 2.5));
    world_from_asset.rotate(Eigen::AngleAxisd(0.8, Vec3d(1, 2, -1).normalized()));
    world_from_asset.scale(1.7);
    return world_from_asset;
}

// A 160x120 camera with barrel distortion and tangential terms.
sim::CameraModel camera() {
    sim::Distortion d;
    d.k1 = -0.15;
    d.k2 = 0.02;
    d.p1 = 5e-4;
    d.p2 = -3e-4;
    return sim::CameraModel(kWidth, kHeight, sim::Intrinsics{140.0, 140.0, 79.5, 59.5, 0.0}, d);
}

// Looks at the box centre from 0.55 diagonals away: 1.1 times the radius of the box's
// bounding sphere, so the camera is outside the box (and the model), close enough for the
// model to fill much of the view (the distorted 160x120 view spans about +-30 degrees).
sim::Affine3d framing(const Aabb& box) {
    const Vec3d position =
        box.centre() + 0.55 * box.diagonal() * Vec3d(0.45, 0.5, 1.0).normalized();
    return *sim::look_at(position, box.centre(), Vec3d::UnitY());
}

struct Render {
    sim::Frame frame{kWidth, kHeight};
    std::vector<Vec3d> points_cam;  // double precision, +inf where no surface
    int hits() const {
        int n = 0;
        for (const Vec3d& p : points_cam) n += p.allFinite() ? 1 : 0;
        return n;
    }
};

Render render(const sim::Scene& scene, const sim::Affine3d& world_from_camera, bool image) {
    Render r;
    GroundTruthOptions options;
    options.points_cam = &r.points_cam;
    const sim::CameraModel model = camera();
    render_ground_truth(scene, model, world_from_camera, options, r.frame);
    if (image) {
        // Direct light through each pixel centre, one path per pixel: deterministic
        // for a given key, so equal scenes give equal bits.
        ImageSettings settings;
        settings.samples_per_pixel = 1;
        settings.filter = PixelFilter::kPoint;
        settings.path.max_bounces = 1;
        const SensorArray array;
        const Lens lens = read_lens(std::nullopt, model.intrinsics().fx * array.pitch_m);
        const CameraImage img =
            render_image(scene, model, lens, array, world_from_camera, settings, SampleKey{});
        auto r_channel = r.frame.add_float("R", "W/(m^2 sr)", "radiance, red");
        auto g_channel = r.frame.add_float("G", "W/(m^2 sr)", "radiance, green");
        auto b_channel = r.frame.add_float("B", "W/(m^2 sr)", "radiance, blue");
        for (std::size_t i = 0; i < img.radiance.size(); ++i) {
            r_channel[i] = static_cast<float>(img.radiance[i][sim::kRed]);
            g_channel[i] = static_cast<float>(img.radiance[i][sim::kGreen]);
            b_channel[i] = static_cast<float>(img.radiance[i][sim::kBlue]);
        }
    }
    return r;
}

// Distance from `p` to the triangle (a, b, c): the closest point by Voronoi regions
// (Ericson, Real-Time Collision Detection, 5.1.5).
double distance_to_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    const Vec3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0) return (p - a).norm();
    const Vec3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3) return (p - b).norm();
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
    const Vec3d cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6) return (p - c).norm();
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
        return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
    }
    const double denom = 1.0 / (va + vb + vc);
    return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// The world-space triangles of every mesh of `instance`, in double.
std::vector<std::array<Vec3d, 3>> world_triangles(const sim::SceneDesc& desc,
                                                  std::uint32_t instance) {
    const sim::Instance& inst = desc.instances[instance];
    std::vector<std::array<Vec3d, 3>> out;
    for (const sim::Geometry& g : desc.prototypes[inst.prototype].geometries) {
        const auto& mesh = std::get<sim::TriangleMesh>(g);
        for (const auto& tri : mesh.triangles) {
            std::array<Vec3d, 3> w;
            for (int k = 0; k < 3; ++k) {
                w[k] = inst.world_from_object * mesh.positions[tri[k]].cast<double>();
            }
            out.push_back(w);
        }
    }
    return out;
}

struct Model {
    const char* path;
    double min_hit_fraction;  // of all pixels; what the framing above gives, with margin
};

// Hit fractions measured with this framing: Box (every form) and BoxVertexColors 0.69,
// Avocado 0.34, Fox 0.20; the thresholds are about 2/3 of that.
const Model kModels[] = {
    {"gltf/Box/glTF/Box.gltf", 0.45},
    {"gltf/Box/glTF-Binary/Box.glb", 0.45},
    {"gltf/Box/glTF-Embedded/Box.gltf", 0.45},
    {"gltf/BoxVertexColors/glTF-Binary/BoxVertexColors.glb", 0.45},
    {"gltf/Avocado/glTF/Avocado.gltf", 0.22},
    {"gltf/Fox/glTF/Fox.gltf", 0.13},
};

void PrintTo(const Model& model, std::ostream* os) { *os << model.path; }

class GltfRenderModel : public ::testing::TestWithParam<Model> {};

TEST_P(GltfRenderModel, RenderedPointsLieOnTheModelInsideItsAccessorBounds) {
    const fs::path path = data_path(GetParam().path);
    const sim::Affine3d world_from_asset = asset_placement();
    sim::SceneDesc desc;
    const scenes::GltfImport import = scenes::import_gltf(path, world_from_asset, "model", desc);
    ASSERT_FALSE(import.instances.empty());
    const sim::Scene scene(std::move(desc));
    const Aabb box = testing::expected_world_box(path, world_from_asset);
    const sim::Affine3d world_from_camera = framing(box);
    const Render r = render(scene, world_from_camera, false);

    // Every point is computed in double on the exact float triangle (Scene::surface), so
    // it leaves its triangle only where Embree's float edge test accepts a hit a few
    // float ulps (2^-23 relative) of the world coordinates outside an edge: 8 ulps of the
    // largest coordinate (measured: at most 1/500 of that, on the Avocado).
    const double coordinates = std::max({box.lo.cwiseAbs().maxCoeff(), box.hi.cwiseAbs().maxCoeff(),
                                         world_from_camera.translation().cwiseAbs().maxCoeff()});
    const double edge_slop = 8.0 * std::ldexp(1.0, -23) * coordinates;
    // The box adds the decimal rounding of the accessor min/max (< 1e-7 of the box,
    // tests/data/README.md; 1e-6 here). A wrong transform moves points by a sizeable
    // fraction of the box.
    const double box_tolerance = edge_slop + 1e-6 * box.diagonal();
    std::vector<std::vector<std::array<Vec3d, 3>>> triangles(scene.desc().instances.size());
    for (std::uint32_t i : import.instances) triangles[i] = world_triangles(scene.desc(), i);

    const auto instance = r.frame.uints("instance");
    double worst = -sim::kInf;
    for (std::size_t i = 0; i < r.points_cam.size(); ++i) {
        const Vec3d& p_cam = r.points_cam[i];
        ASSERT_EQ(p_cam.allFinite(), instance[i] != 0) << "pixel " << i;
        if (!p_cam.allFinite()) continue;
        const Vec3d p_world = world_from_camera * p_cam;
        worst = std::max(worst, box.excess(p_world));
        ASSERT_LE(box.excess(p_world), box_tolerance)
            << "pixel " << i << " at " << p_world.transpose() << " outside [" << box.lo.transpose()
            << "] - [" << box.hi.transpose() << "]";
        // On a triangle of the instance the pixel reports, so the depth along the
        // pixel's ray is right, not just inside the box.
        double nearest = sim::kInf;
        for (const auto& t : triangles.at(instance[i] - 1)) {
            nearest = std::min(nearest, distance_to_triangle(p_world, t[0], t[1], t[2]));
        }
        ASSERT_LE(nearest, edge_slop) << "pixel " << i << " at " << p_world.transpose();
    }
    const double fraction = static_cast<double>(r.hits()) / r.frame.pixel_count();
    EXPECT_GT(fraction, GetParam().min_hit_fraction) << "the model must fill much of the view";
    // The box is tight around what is seen, so the containment above is not vacuous:
    // some rendered point comes within 10% of the diagonal of its boundary (measured:
    // 0.07% for the boxes, whose corners are vertices; 4-5% for Avocado and Fox, whose
    // rotated accessor boxes have corners off the mesh).
    EXPECT_GT(worst, -0.1 * box.diagonal());
}

INSTANTIATE_TEST_SUITE_P(SampleModels, GltfRenderModel, ::testing::ValuesIn(kModels),
                         [](const ::testing::TestParamInfo<Model>& param) {
                             std::string name =
                                 fs::path(param.param.path).stem().string() + "_" +
                                 fs::path(param.param.path).parent_path().filename().string();
                             for (char& c : name) {
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             }
                             return name;
                         });

// Bit-for-bit equality of two frames: the same channels in the same order, with the
// same bytes (NaN payloads included).
void expect_identical(const sim::Frame& a, const sim::Frame& b, const std::string& label) {
    ASSERT_EQ(a.channels().size(), b.channels().size()) << label;
    for (std::size_t c = 0; c < a.channels().size(); ++c) {
        const sim::Channel& ca = a.channels()[c];
        const sim::Channel& cb = b.channels()[c];
        ASSERT_EQ(ca.name, cb.name) << label;
        ASSERT_EQ(ca.type(), cb.type()) << label << " " << ca.name;
        const auto bytes = [](const sim::Channel& ch) {
            return std::visit(
                [](const auto& v) {
                    return std::string(reinterpret_cast<const char*>(v.data()),
                                       v.size() * sizeof(v[0]));
                },
                ch.data);
        };
        EXPECT_TRUE(bytes(ca) == bytes(cb)) << label << ": channel " << ca.name << " differs";
    }
}

TEST(GltfRender, BoxFormsRenderIdenticalFrames) {
    const char* const forms[] = {"gltf/Box/glTF/Box.gltf", "gltf/Box/glTF-Binary/Box.glb",
                                 "gltf/Box/glTF-Embedded/Box.gltf"};
    const sim::Affine3d world_from_asset = asset_placement();
    const Aabb box = testing::expected_world_box(data_path(forms[0]), world_from_asset);
    const sim::Affine3d world_from_camera = framing(box);
    std::vector<Render> renders;
    for (const char* form : forms) {
        sim::SceneDesc desc;
        scenes::import_gltf(data_path(form), world_from_asset, "box", desc);
        // A point light beside the camera, so the image has shading and specular.
        desc.lights.push_back(sim::PointLight{world_from_camera * Vec3d(0.5, -0.8, 0.0),
                                              sim::make_spectrum(40.0, 30.0, 20.0, 0.0),
                                              {}});
        const sim::Scene scene(std::move(desc));
        renders.push_back(render(scene, world_from_camera, true));
    }
    // Meaningful: the box covers much of the view and is lit (its red base colour gives a
    // positive red channel on most hit pixels).
    const Render& first = renders.front();
    ASSERT_GT(first.hits(), kWidth * kHeight / 3);
    const auto red = first.frame.floats("R");
    int lit = 0;
    for (float v : red) lit += v > 0.0f ? 1 : 0;
    EXPECT_GT(lit, first.hits() / 2);
    ASSERT_NE(first.frame.find("Z"), nullptr);
    ASSERT_NE(first.frame.find("B"), nullptr);
    for (std::size_t k = 1; k < renders.size(); ++k) {
        expect_identical(first.frame, renders[k].frame, forms[k]);
        EXPECT_TRUE(std::memcmp(first.points_cam.data(), renders[k].points_cam.data(),
                                first.points_cam.size() * sizeof(Vec3d)) == 0)
            << forms[k] << ": camera-frame points differ";
    }
}

struct Stats {
    double mean = 0.0;
    double stddev = 0.0;
};

Stats stats_over_hits(std::span<const float> values, const Render& r) {
    double sum = 0.0, sum2 = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < values.size(); ++i) {
        if (!r.points_cam[i].allFinite() || !std::isfinite(values[i])) continue;
        sum += values[i];
        sum2 += static_cast<double>(values[i]) * values[i];
        ++n;
    }
    const double mean = sum / n;
    return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean))};
}

TEST(GltfRender, AvocadoBaseColourTextureIsVisible) {
    const fs::path path = data_path("gltf/Avocado/glTF/Avocado.gltf");
    const sim::Affine3d world_from_asset = asset_placement();
    sim::SceneDesc textured;
    scenes::import_gltf(path, world_from_asset, "avocado", textured);
    // One distant light and direct lighting only (render() traces 1 bounce): the two
    // renders differ only by the texture, pixel for pixel.
    textured.lights.push_back(
        sim::DirectionalLight{Vec3d(0.2, -0.6, -1.0).normalized(), sim::Spectrum::Constant(3.0)});
    sim::SceneDesc untextured = textured;
    int removed = 0;
    for (sim::Material& m : untextured.materials) {
        removed += m.base_color_texture.valid() ? 1 : 0;
        m.base_color_texture = sim::TextureRef{};
    }
    ASSERT_EQ(removed, 1) << "the Avocado has one base-colour texture";

    const Aabb box = testing::expected_world_box(path, world_from_asset);
    const sim::Affine3d world_from_camera = framing(box);
    const sim::Scene textured_scene(std::move(textured));
    const sim::Scene untextured_scene(std::move(untextured));
    const Render with = render(textured_scene, world_from_camera, true);
    const Render without = render(untextured_scene, world_from_camera, true);
    ASSERT_GT(with.hits(), kWidth * kHeight / 5);
    ASSERT_EQ(with.points_cam.size(), without.points_cam.size());
    for (std::size_t i = 0; i < with.points_cam.size(); ++i) {
        ASSERT_EQ(with.points_cam[i].allFinite(), without.points_cam[i].allFinite()) << i;
    }

    for (const char* channel : {"R", "G", "B"}) {
        // Per-pixel ratio textured / untextured: the texture's effect alone (lighting,
        // shading and specular terms are the same in both renders).
        const auto a_px = with.frame.floats(channel);
        const auto b_px = without.frame.floats(channel);
        std::vector<float> ratio(a_px.size(), sim::kNaNF);
        for (std::size_t i = 0; i < a_px.size(); ++i) {
            if (with.points_cam[i].allFinite() && b_px[i] > 1e-6f) ratio[i] = a_px[i] / b_px[i];
        }
        const Stats q = stats_over_hits(ratio, with);
        // The colour map varies strongly over the model (its texels span dark brown to
        // light green) and darkens it; 0.2 and 0.8 are wide margins.
        EXPECT_GT(q.stddev, 0.2 * q.mean) << channel;
        EXPECT_LT(q.mean, 0.8) << channel;
    }
    // The texture is green, yellow and brown: green exceeds blue (measured 3.8 times).
    EXPECT_GT(stats_over_hits(with.frame.floats("G"), with).mean,
              1.5 * stats_over_hits(with.frame.floats("B"), with).mean);
    // And the renders differ at nearly every hit pixel.
    const auto g_with = with.frame.floats("G");
    const auto g_without = without.frame.floats("G");
    int different = 0;
    for (std::size_t i = 0; i < g_with.size(); ++i) {
        if (with.points_cam[i].allFinite() && std::fabs(g_with[i] - g_without[i]) > 0.01f) {
            ++different;
        }
    }
    EXPECT_GT(different, 0.9 * with.hits());
}

}  // namespace
}  // namespace depthsim::sensors
