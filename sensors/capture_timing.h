#pragma once
// Where the time of one capture goes, for `depthsim render --stats` (docs/cli/render.md#stats).
// A sensor marks the phases of its capture() with PhaseTimer; they record only when the
// caller asked, by setting FrameRequest::timing, and never change a result.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>

namespace depthsim::sim {
class TraceClock;
}

namespace depthsim::sensors {

/// The phases of a capture: the render (light transport: camera paths, their shading and
/// the correlation of returns as they arrive), the ground truth, and the sensor model (the
/// pixel and tap model after the render: electrons, noise, ADC, ToF taps, SPAD counts).
enum class CapturePhase : std::size_t { kRender, kGroundTruth, kSensorModel };
inline constexpr std::size_t kCapturePhaseCount = 3;

/// One phase of a capture, summed over its PhaseTimers.
struct PhaseTime {
    double wall_s = 0.0;          // wall-clock time, s
    double trace_thread_s = 0.0;  // time inside ray-tracer queries meanwhile, summed over threads
};

/// The phase times of one capture. Give one per capture (it is not thread-safe).
struct CaptureTiming {
    /// The clock the scene's ray tracer feeds (sim::Scene::set_trace_clock), or null: then no
    /// tracing time is recorded.
    const sim::TraceClock* trace = nullptr;
    std::array<PhaseTime, kCapturePhaseCount> phases{};

    PhaseTime& operator[](CapturePhase p) { return phases[static_cast<std::size_t>(p)]; }
    const PhaseTime& operator[](CapturePhase p) const {
        return phases[static_cast<std::size_t>(p)];
    }
};

/// Adds the time until its destruction to `phase` of `timing`; does nothing when `timing` is
/// null. The phases of one capture must not nest, and its tracing is what the clock counted
/// meanwhile, so no other capture may trace at the same time (the pipeline renders one
/// capture at a time).
class PhaseTimer {
  public:
    PhaseTimer(CaptureTiming* timing, CapturePhase phase);
    ~PhaseTimer();
    PhaseTimer(const PhaseTimer&) = delete;
    PhaseTimer& operator=(const PhaseTimer&) = delete;

  private:
    CaptureTiming* m_timing;
    CapturePhase m_phase;
    std::chrono::steady_clock::time_point m_start;
    std::uint64_t m_trace_start = 0;
};

}  // namespace depthsim::sensors
