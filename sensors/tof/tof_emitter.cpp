#include "sensors/tof/tof_emitter.h"

namespace depthsim::sensors {

using sim::Range;

namespace {

sim::EmissionProfile cone(double fov_rad) {
    sim::EmissionProfile p;
    p.kind = sim::EmissionProfile::Kind::kSpot;
    p.axis = sim::Vec3d::UnitZ();
    p.outer_rad = 0.5 * fov_rad;
    p.inner_rad = 0.9 * p.outer_rad;
    return p;
}

}  // namespace

sim::PointLight TofEmitter::light(const sim::Affine3d& world_from_camera) const {
    sim::PointLight l;
    l.position_m = world_from_camera * offset_m;
    l.power_w = sim::make_spectrum(0.0, 0.0, 0.0, power_w);
    l.profile = profile;
    l.profile.axis = (world_from_camera.linear() * profile.axis).normalized();
    return l;
}

nlohmann::json TofEmitter::to_json() const {
    nlohmann::json j = {{"power_w", power_w},
                        {"wavelength_nm", wavelength_nm},
                        {"offset_m", {offset_m.x(), offset_m.y(), offset_m.z()}}};
    if (continuous_wave) j["modulation_phase_deg"] = modulation_phase_rad * 180.0 / sim::kPi;
    j["on_frames"] = on_frames.to_json();
    j["seen_by_other_sensors"] = seen_by_others;
    if (profile.kind == sim::EmissionProfile::Kind::kSpot) {
        j["fov_deg"] = 2.0 * profile.outer_rad * 180.0 / sim::kPi;
    }
    return j;
}

TofEmitter read_tof_emitter(const std::optional<sim::Params>& block, bool continuous_wave) {
    TofEmitter e;
    e.continuous_wave = continuous_wave;
    e.profile = cone(sim::radians(120.0));
    if (!block) return e;
    e.power_w = block->number("power_w", 1.0, Range::positive());
    e.wavelength_nm = block->number("wavelength_nm", 850.0, Range::closed(700.0, 1700.0));
    e.offset_m = block->vec3("offset_m", sim::Vec3d::Zero());
    if (continuous_wave) {
        e.modulation_phase_rad =
            sim::radians(block->number("modulation_phase_deg", 0.0, Range::closed(-360.0, 360.0)));
    }
    e.on_frames = read_frame_selection(*block);
    e.seen_by_others = block->boolean("seen_by_other_sensors", true);
    if (const auto profile = block->optional_object("profile")) {
        if (block->has("fov_deg"))
            block->fail("fov_deg", "give either fov_deg or profile, not both");
        e.profile.axis = sim::Vec3d::UnitZ();
        const std::string type = profile->choice("type", {"cosine", "table"});
        if (type == "cosine") {
            e.profile.kind = sim::EmissionProfile::Kind::kCosinePower;
            e.profile.exponent = profile->number("exponent", 1.0, Range::closed(0.0, 1e4));
        } else {
            e.profile.kind = sim::EmissionProfile::Kind::kTable;
            const nlohmann::json& angles = profile->raw("angles_deg");
            const nlohmann::json& values = profile->raw("relative_intensity");
            if (!angles.is_array() || angles.size() < 2 || !values.is_array() ||
                values.size() != angles.size()) {
                profile->fail("angles_deg",
                              "angles_deg and relative_intensity must be arrays of the same "
                              "length (at least 2)");
            }
            for (std::size_t i = 0; i < angles.size(); ++i) {
                const bool ok = angles[i].is_number() && values[i].is_number() &&
                                values[i].get<double>() >= 0.0 &&
                                (i == 0 ? angles[i].get<double>() == 0.0
                                        : angles[i].get<double>() > angles[i - 1].get<double>());
                if (!ok) {
                    profile->fail_value("angles_deg",
                                        "must increase strictly from 0, with intensities >= 0");
                }
                e.profile.table_angle_rad.push_back(sim::radians(angles[i].get<double>()));
                e.profile.table_value.push_back(values[i].get<double>());
            }
        }
        profile->finish();
    } else {
        e.profile = cone(sim::radians(block->number("fov_deg", 120.0, Range::open(0.0, 360.0))));
    }
    block->finish();
    return e;
}

}  // namespace depthsim::sensors
