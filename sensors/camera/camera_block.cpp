#include "sensors/camera/camera_block.h"

#include "sim/lens_params.h"
#include "sim/pose.h"

namespace depthsim::sensors {

namespace {

using sim::Range;

// The photosites and pixel model of the "pixel" block, or of an empty one (then
// recorded, so the sidecar lists the defaults in use).
void read_pixel(const sim::Params& block, CameraBlock& s) {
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
}

}  // namespace

CameraBlock read_camera_block(const sim::Params& block) {
    CameraBlock s;
    s.camera = read_camera_config(block);
    read_pixel(block, s);
    s.lens = read_lens(block.optional_object("lens"), s.camera.intrinsics.fx * s.array.pitch_m);
    if (!block.has("lens")) block.record("lens", s.lens.to_json());
    s.image.exposure_s = block.number("exposure_s", 0.01, Range::positive());
    if (const auto render = block.optional_object("render")) {
        read_render_sampling(*render, s.image.samples_per_pixel, s.image.filter, s.image.path);
    } else {
        block.record("render", render_json(s.image));
    }
    return s;
}

nlohmann::json render_json(const ImageSettings& s) {
    return {{"samples_per_pixel", s.samples_per_pixel},
            {"max_bounces", s.path.max_bounces},
            {"russian_roulette", s.path.russian_roulette},
            {"roulette_after", s.path.roulette_after},
            {"pixel_filter", s.filter == PixelFilter::kPoint ? "point" : "box"},
            {"sampler", std::string(sim::sampler_name(s.path.sampler))}};
}

void describe_camera_geometry(const char* sensor_type, const CameraConfig& camera,
                              const sim::Affine3d& world_from_camera, const Lens& lens,
                              const SensorArray& array, const FrameRequest& request,
                              nlohmann::json& meta) {
    meta["sensor_type"] = sensor_type;
    meta["width"] = camera.width;
    meta["height"] = camera.height;
    meta["intrinsics"] = sim::intrinsics_json(camera.intrinsics);
    meta["distortion"] = sim::distortion_json(camera.distortion);
    meta["distortion_model"] = "opencv";  // cv::projectPoints, 12 coefficients
    meta["world_from_camera"] = sim::matrix4_json(world_from_camera.matrix());
    meta["camera_frame"] = "opencv: x right, y down, z forward";
    meta["pixel_convention"] = "centre of pixel (i, j) at (u, v) = (i, j)";
    meta["lens"] = lens.to_json();
    meta["photosites"] = array.to_json();
    meta["frame"] = request.frame;
    meta["time_s"] = request.time_s;
}

void describe_camera_block(const char* sensor_type, const CameraBlock& block,
                           std::uint32_t adc_max_dn, const FrameRequest& request,
                           nlohmann::json& meta) {
    describe_camera_geometry(sensor_type, block.camera, block.camera.world_from_camera, block.lens,
                             block.array, request, meta);
    meta["units"] = {{"length", "m"}, {"time", "s"}, {"angle", "rad"}, {"radiance", "W/(m^2 sr)"},
                     {"pixel", "px"}, {"raw", "DN"}, {"charge", "e-"}};
    meta["exposure_s"] = block.image.exposure_s;
    meta["render"] = render_json(block.image);
    meta["adc_max_dn"] = adc_max_dn;
}

}  // namespace depthsim::sensors
