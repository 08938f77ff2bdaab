#include "sensors/camera/camera_view.h"

#include "sensors/camera/ground_truth_render.h"
#include "sim/lens_params.h"
#include "sim/pose.h"

#include <cmath>
#include <string>

namespace depthsim::sensors {

namespace {

using sim::Range;

ImageSettings read_render(const std::optional<sim::Params>& block, double exposure_s) {
    ImageSettings s;
    s.exposure_s = exposure_s;
    if (block) read_render_sampling(*block, s.samples_per_pixel, s.filter, s.path);
    return s;
}

}  // namespace

nlohmann::json render_json(const ImageSettings& s) {
    return {{"samples_per_pixel", s.samples_per_pixel},
            {"max_bounces", s.path.max_bounces},
            {"russian_roulette", s.path.russian_roulette},
            {"roulette_after", s.path.roulette_after},
            {"pixel_filter", s.filter == PixelFilter::kPoint ? "point" : "box"}};
}

CameraSettings read_camera_settings(const sim::Params& block) {
    CameraSettings s;
    s.camera = read_camera_config(block);
    const std::optional<sim::Params> pixel = block.optional_object("pixel");
    if (pixel) {
        s.array = read_sensor_array(*pixel);
        s.pixel = read_pixel_model(*pixel);
        pixel->finish();
    } else {
        const sim::Params empty = sim::Params::root(nlohmann::json::object(), block.file());
        s.array = read_sensor_array(empty);
        s.pixel = read_pixel_model(empty);
        block.record("pixel", empty.resolved());
    }
    s.lens = read_lens(block.optional_object("lens"), s.camera.intrinsics.fx * s.array.pitch_m);
    if (!block.has("lens")) block.record("lens", s.lens.to_json());
    const double exposure_s = block.number("exposure_s", 0.01, Range::positive());
    s.image = read_render(block.optional_object("render"), exposure_s);
    if (!block.has("render")) block.record("render", render_json(s.image));
    s.render_image = block.boolean("image", true);
    s.ground_truth = block.boolean("ground_truth", true);
    s.fpn_maps = block.boolean("fpn_maps", false);
    if (!s.render_image && !s.ground_truth) {
        block.fail("image", "image and ground_truth cannot both be false");
    }
    return s;
}

CameraView::CameraView(CameraSettings settings)
    : m_s(std::move(settings)),
      m_model(m_s.camera.width, m_s.camera.height, m_s.camera.intrinsics, m_s.camera.distortion),
      m_pixel_model(m_s.pixel, m_s.camera.width, m_s.camera.height) {}

sim::Frame CameraView::render(const sim::Scene& scene, const FrameRequest& request,
                              std::uint32_t stream, std::vector<sim::Vec3d>* points_cam,
                              const sim::Emitters* sensor_emitters) const {
    sim::Frame frame(m_s.camera.width, m_s.camera.height);
    if (m_s.render_image) add_image(scene, request, stream, sensor_emitters, frame);
    if (m_s.ground_truth) {
        GroundTruthOptions options;
        options.points_cam = points_cam;
        render_ground_truth(scene, m_model, m_s.camera.world_from_camera, options, frame);
        if (m_s.lens.model == LensModel::kThinLens) add_circle_of_confusion(frame);
    }
    describe(request, frame.metadata());
    return frame;
}

void CameraView::add_image(const sim::Scene& scene, const FrameRequest& request,
                           std::uint32_t stream, const sim::Emitters* sensor_emitters,
                           sim::Frame& frame) const {
    const SampleKey key{request.seed, static_cast<std::uint32_t>(request.frame), stream};
    const CameraImage image =
        render_image(scene, m_model, m_s.lens, m_s.array, m_s.camera.world_from_camera, m_s.image,
                     key, sensor_emitters);
    const char* descriptions[sim::kBandCount] = {"radiance, red band", "radiance, green band",
                                                 "radiance, blue band",
                                                 "radiance, near-infrared band"};
    for (int b = 0; b < sim::kBandCount; ++b) {
        auto channel =
            frame.add_float(std::string(sim::kBandNames[b]), "W/(m^2 sr)", descriptions[b]);
        for (std::size_t i = 0; i < image.radiance.size(); ++i) {
            channel[i] = static_cast<float>(image.radiance[i][b]);
        }
    }
    const PixelReadout readout = m_pixel_model.read_out(image.signal_e, m_s.image.exposure_s,
                                                        {key.seed, key.frame, key.sensor});
    frame.add(sim::Channel{"raw", "DN", "digital numbers from the EMVA 1288 pixel model",
                           readout.raw_dn});
    frame.add(sim::Channel{"electrons_mean", "e-",
                           "noise-free expected electrons (signal, dark, offsets, saturation)",
                           readout.electrons_mean});
    if (m_s.fpn_maps) {
        frame.add(sim::Channel{"dsnu", "e-", "fixed dark offset per pixel (DSNU and column)",
                               m_pixel_model.dsnu_map()});
        frame.add(sim::Channel{"prnu", "", "fixed gain per pixel (PRNU, 1 = nominal)",
                               m_pixel_model.prnu_map()});
    }
}

void CameraView::add_circle_of_confusion(sim::Frame& frame) const {
    const auto z = frame.floats("Z");
    std::vector<float> coc(z.size());
    for (std::size_t i = 0; i < z.size(); ++i) {
        coc[i] = static_cast<float>(circle_of_confusion_px(m_s.lens, m_s.array.pitch_m, z[i]));
    }
    frame.add(sim::Channel{"coc_px", "px",
                           "thin-lens circle-of-confusion diameter at the ground-truth depth",
                           std::move(coc)});
}

void CameraView::describe(const FrameRequest& request, nlohmann::json& meta) const {
    meta["sensor_type"] = "camera";
    meta["width"] = m_s.camera.width;
    meta["height"] = m_s.camera.height;
    meta["intrinsics"] = sim::intrinsics_json(m_s.camera.intrinsics);
    meta["distortion"] = sim::distortion_json(m_s.camera.distortion);
    meta["distortion_model"] = "opencv";  // cv::projectPoints, 12 coefficients
    meta["world_from_camera"] = sim::matrix4_json(m_s.camera.world_from_camera.matrix());
    meta["camera_frame"] = "opencv: x right, y down, z forward";
    meta["pixel_convention"] = "centre of pixel (i, j) at (u, v) = (i, j)";
    meta["units"] = {{"length", "m"}, {"time", "s"}, {"angle", "rad"}, {"radiance", "W/(m^2 sr)"},
                     {"pixel", "px"}, {"raw", "DN"}, {"charge", "e-"}};
    meta["lens"] = m_s.lens.to_json();
    meta["photosites"] = m_s.array.to_json();
    meta["exposure_s"] = m_s.image.exposure_s;
    meta["render"] = render_json(m_s.image);
    meta["adc_max_dn"] = m_pixel_model.max_dn();
    meta["frame"] = request.frame;
    meta["time_s"] = request.time_s;
}

}  // namespace depthsim::sensors
