#include "sensors/tof/tof_blocks.h"

namespace depthsim::sensors {

TransientSettings read_tof_render(const std::optional<sim::Params>& block) {
    TransientSettings s;
    s.path.max_bounces = 2;
    if (block) read_render_sampling(*block, s.samples_per_pixel, s.filter, s.path);
    return s;
}

void read_tof_pixel(const sim::Params& block, double emitter_wavelength_nm, SensorArray& array,
                    PixelModelParams& model) {
    const std::optional<sim::Params> pixel = block.optional_object("pixel");
    const sim::Params empty = sim::Params::root(nlohmann::json::object(), block.file());
    const sim::Params& p = pixel ? *pixel : empty;
    // A ToF camera sees through a band-pass filter at its emitter's wavelength.
    SensorArray defaults;
    defaults.pitch_m = kTofPitchM;
    defaults.quantum_efficiency[0] = sim::make_spectrum(0.0, 0.0, 0.0, 0.35);
    defaults.wavelength_m[sim::kNir] = emitter_wavelength_nm * 1e-9;
    array = read_sensor_array(p, defaults);
    model = read_pixel_model(p);
    p.finish();
    // Without a block, the defaults in use are recorded as the block would have them.
    if (!pixel) block.record("pixel", empty.resolved());
}

}  // namespace depthsim::sensors
