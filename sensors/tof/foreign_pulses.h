#pragma once
// How a pulsed ToF sensor receives other sensors' light (sensors/emission.h). Each foreign
// light is traced at its mean power; every window in which it is on during the frame's
// pulse train contributes one part:
// - a pulse train of the receiver's own period: its pulses arrive `delay_s` after each of the
//   receiver's triggers (the two trains' offset, modulo the period), so its returns are
//   gated (or binned) as the receiver's own are, delayed, at the light's peak rate;
// - anything else (another period, CW modulation, a projector): unpulsed light, whose rate
//   adds to the ambient.
// `scale` is the share of the receiver's train the window covers, times the peak-to-mean
// ratio for aligned pulses. The receiver's pulse shape stands for the other's.

#include <cmath>
#include <cstddef>
#include <vector>

namespace depthsim::sensors {

struct ForeignPulsePart {
    double scale = 0.0;
    bool pulsed = false;  // aligned with the receiver's triggers
    double delay_s = 0.0;
};

/// Per foreign light (light 1, 2, ... of the receiver's emitter set), its parts.
using ForeignPulseParts = std::vector<std::vector<ForeignPulsePart>>;

/// A return of foreign light `light` (>= 1) of `rate` over `length_m`, split into its parts:
/// `pulsed(rate, delay_s)` for the aligned ones (delay_s from the receiver's trigger),
/// `unpulsed(rate)` for the others (and for a directional source, which has no path).
template <typename Pulsed, typename Unpulsed>
void route_foreign_return(const ForeignPulseParts& parts, std::size_t light, double rate,
                          double length_m, double speed_of_light, Pulsed pulsed,
                          Unpulsed unpulsed) {
    for (const ForeignPulsePart& part : parts.at(light - 1)) {
        if (part.pulsed && std::isfinite(length_m)) {
            pulsed(rate * part.scale, length_m / speed_of_light + part.delay_s);
        } else {
            unpulsed(rate * part.scale);
        }
    }
}

}  // namespace depthsim::sensors
