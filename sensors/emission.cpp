#include "sensors/emission.h"

#include "sim/error.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace depthsim::sensors {

namespace {

// Scales a light's power (irradiance, radiance) by `w`.
void scale_light(sim::Light& light, double w) {
    std::visit(
        [w](auto& l) {
            using L = std::decay_t<decltype(l)>;
            if constexpr (std::is_same_v<L, sim::PointLight> ||
                          std::is_same_v<L, sim::ProjectorLight>) {
                l.power_w *= w;
            } else if constexpr (std::is_same_v<L, sim::DirectionalLight>) {
                l.irradiance_w_m2 *= w;
            } else {
                l.radiance_w_m2_sr *= w;
            }
        },
        light);
}

}  // namespace

FrameSelection read_frame_selection(const sim::Params& block) {
    FrameSelection s;
    const auto on = block.optional_object("on_frames");
    if (!on) return s;
    s.every = on->integer("every", 1, 1, std::numeric_limits<std::int32_t>::max());
    s.first = on->integer("first", 0, 0, std::numeric_limits<std::int32_t>::max());
    on->finish();
    return s;
}

EmissionSet::EmissionSet(std::vector<Emitter> emitters, double scene_rate_hz, std::uint64_t seed)
    : m_emitters(std::move(emitters)), m_rate_hz(scene_rate_hz), m_seed(seed) {
    DS_CHECK(scene_rate_hz > 0.0, "rate {}", scene_rate_hz);
}

std::vector<EmissionWindow> EmissionSet::windows(std::size_t e, double t0, double t1) const {
    const Emitter& em = m_emitters.at(e);
    std::vector<EmissionWindow> out;
    if (!(t1 > t0) || em.emission.frame_windows.empty()) return out;
    double reach = 0.0;  // the latest window end after a trigger
    for (const EmissionWindow& w : em.emission.frame_windows) reach = std::max(reach, w.end_s);
    const double rate = em.clock.rate(m_rate_hz);
    const double margin = 8.0 * em.clock.trigger_jitter_s;
    // Frames whose trigger can fall in [t0 - reach - margin, t1 + margin].
    const double lo = std::floor((t0 - reach - margin - em.clock.time_offset_s) * rate) - 1.0;
    const double hi = std::ceil((t1 + margin - em.clock.time_offset_s) * rate) + 1.0;
    DS_CHECK(hi - lo < 1e7, "{} frames of an emitter overlap [{}, {}]", hi - lo, t0, t1);
    for (auto n = static_cast<std::int64_t>(std::max(lo, 0.0)); n <= static_cast<std::int64_t>(hi);
         ++n) {
        if (!em.emission.on_frames.selects(n)) continue;
        const double trigger = em.clock.frame_time_s(n, m_rate_hz, m_seed, em.sensor_index);
        for (EmissionWindow w : em.emission.frame_windows) {
            w.pulse_origin_s += trigger;
            w.start_s = std::max(t0, trigger + w.start_s);
            w.end_s = std::min(t1, trigger + w.end_s);
            if (w.end_s > w.start_s) out.push_back(w);
        }
    }
    std::sort(out.begin(), out.end(), [](const EmissionWindow& a, const EmissionWindow& b) {
        return a.start_s < b.start_s;
    });
    return out;
}

std::vector<std::size_t> EmissionSet::others_on(std::uint32_t self, double t0, double t1) const {
    std::vector<std::size_t> out;
    for (std::size_t e = 0; e < m_emitters.size(); ++e) {
        if (m_emitters[e].sensor_index != self && !windows(e, t0, t1).empty()) out.push_back(e);
    }
    return out;
}

std::vector<sim::Light> foreign_lights(const EmissionSet* set, std::uint32_t self, double t0,
                                       double t1) {
    std::vector<sim::Light> out;
    if (set == nullptr || !(t1 > t0)) return out;
    for (std::size_t e : set->others_on(self, t0, t1)) {
        const std::vector<EmissionWindow> windows = set->windows(e, t0, t1);
        // Per light: the time it is on and the middle of that time.
        std::vector<double> on_s, weighted_mid;
        for (const EmissionWindow& w : windows) {
            if (w.light >= on_s.size()) {
                on_s.resize(w.light + 1, 0.0);
                weighted_mid.resize(w.light + 1, 0.0);
            }
            on_s[w.light] += w.end_s - w.start_s;
            weighted_mid[w.light] += (w.end_s - w.start_s) * 0.5 * (w.start_s + w.end_s);
        }
        for (std::size_t l = 0; l < on_s.size(); ++l) {
            if (!(on_s[l] > 0.0)) continue;
            sim::Light light = set->emitter(e).emission.light_at(l, weighted_mid[l] / on_s[l]);
            scale_light(light, on_s[l] / (t1 - t0));
            out.push_back(std::move(light));
        }
    }
    return out;
}

}  // namespace depthsim::sensors
