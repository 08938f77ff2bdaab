#include "sensors/tof/tof_blocks.h"

namespace depthsim::sensors {

TransientSettings read_tof_render(const std::optional<sim::Params>& block) {
    TransientSettings s;
    s.path.max_bounces = 2;
    if (!block) return s;
    s.samples_per_pixel = static_cast<int>(block->integer("samples_per_pixel", 4, 1, 65536));
    s.path.max_bounces = static_cast<int>(block->integer("max_bounces", 2, 0, 64));
    s.path.russian_roulette = block->boolean("russian_roulette", true);
    s.path.roulette_after = static_cast<int>(block->integer("roulette_after", 3, 0, 64));
    s.filter = block->choice("pixel_filter", {"box", "point"}, "box") == "point"
                   ? PixelFilter::kPoint
                   : PixelFilter::kBox;
    block->finish();
    return s;
}

void read_tof_pixel(const sim::Params& block, double emitter_wavelength_nm, SensorArray& array,
                    PixelModelParams& model) {
    const std::optional<sim::Params> pixel = block.optional_object("pixel");
    const sim::Params empty = sim::Params::root(nlohmann::json::object(), block.file());
    const sim::Params& p = pixel ? *pixel : empty;
    const bool qe_given = p.has("quantum_efficiency");
    const bool wavelengths_given = p.has("band_wavelength_nm");
    SensorArray defaults;
    defaults.pitch_m = kTofPitchM;
    array = read_sensor_array(p, defaults);
    model = read_pixel_model(p);
    p.finish();
    // A ToF camera sees through a band-pass filter at its emitter's wavelength.
    if (!qe_given) array.quantum_efficiency[0] = sim::make_spectrum(0.0, 0.0, 0.0, 0.35);
    if (!wavelengths_given) array.wavelength_m[sim::kNir] = emitter_wavelength_nm * 1e-9;
    if (!pixel) {  // record the defaults in use, as a given block records its values
        nlohmann::json j = array.to_json();
        const PixelModelParams& m = model;
        j.update({{"dark_current_e_s", m.dark_current_e_s}, {"read_noise_e", m.read_noise_e},
                  {"dsnu_e", m.dsnu_e}, {"prnu", m.prnu}, {"column_fpn_e", m.column_fpn_e},
                  {"full_well_e", m.full_well_e}, {"gain_dn_per_e", m.gain_dn_per_e},
                  {"black_level_dn", m.black_level_dn}, {"adc_bits", m.adc_bits},
                  {"noise", m.noise}, {"shot_noise", m.shot_noise}, {"saturation", m.saturation},
                  {"serial_number", m.serial_number}});
        block.record("pixel", j);
    }
}

}  // namespace depthsim::sensors
