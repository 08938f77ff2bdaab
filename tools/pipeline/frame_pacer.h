#pragma once
// Pacing frames to a frame rate: `depthsim render --realtime` (docs/cli/render.md#realtime),
// and the unit a sensor served as a live device builds on.
//
// The schedule starts with the stream: the first frame is let out when it is ready, at t0,
// and frame k (k = 0 for the first) is due at t0 + k / rate_hz. A frame ready before it is due
// is held until then; one ready after is let out at once and counted late. Lateness never
// moves the schedule: a frame after a late one may be on time again. The first frame's own
// time (warm-up included) is not judged; --stats reports it.
//
// The clock is injected (PacerClock), so tests run the schedule on a fake clock without
// sleeping.

#include <cstdint>

namespace depthsim::pipeline {

/// The clock a FramePacer reads and waits on.
class PacerClock {
  public:
    virtual ~PacerClock() = default;
    /// Seconds since a fixed origin; never decreases.
    virtual double now_s() = 0;
    /// Returns once now_s() >= t_s (at once if it already is).
    virtual void sleep_until(double t_s) = 0;
};

/// std::chrono::steady_clock. sleep_until() waits in steps of at most 50 ms and calls
/// sim::check_interrupt() before each, so SIGINT or SIGTERM ends a long wait with
/// sim::Interrupted.
class SteadyPacerClock final : public PacerClock {
  public:
    double now_s() override;
    void sleep_until(double t_s) override;
};

/// One frame through the pacer; times are seconds after t0, the first frame's release.
struct PacedFrame {
    std::int64_t index = 0;   // k: 0 for the first frame
    double due_s = 0.0;       // k / rate_hz
    double ready_s = 0.0;     // when the frame was handed to release()
    double released_s = 0.0;  // when release() returned: max(ready_s, due_s) on a real clock
    double late_s = 0.0;      // ready_s - due_s when positive, else 0
    double interval_s = 0.0;  // released_s minus the previous frame's (0 for the first)

    bool late() const { return late_s > 0.0; }
    /// The rate this frame achieved, 1 / interval_s (0 for the first frame).
    double fps() const;
};

/// Every frame released so far.
struct PaceSummary {
    double rate_hz = 0.0;
    std::int64_t frames = 0;
    std::int64_t late = 0;      // frames ready after they were due
    double worst_late_s = 0.0;  // the largest late_s, 0 when none was late
    double elapsed_s = 0.0;     // from the first release to the last

    /// The sustained rate, (frames - 1) / elapsed_s: exactly rate_hz when none was late (0
    /// before the second frame).
    double fps() const;
};

class FramePacer {
  public:
    /// A schedule of `rate_hz` (> 0 and finite; InternalError otherwise) on `clock`, which
    /// must outlive the pacer.
    FramePacer(double rate_hz, PacerClock& clock);

    /// The next frame is ready: waits until it is due, if it is early, and says how it went.
    /// The first call starts the schedule.
    PacedFrame release();

    const PaceSummary& summary() const { return m_summary; }

  private:
    PacerClock& m_clock;
    double m_t0_s = 0.0;            // the first frame's release, on the clock
    double m_last_release_s = 0.0;  // after t0
    PaceSummary m_summary;
};

}  // namespace depthsim::pipeline
