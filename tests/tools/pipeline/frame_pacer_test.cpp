// The --realtime pacer on a fake clock: early frames wait exactly until they are due, late
// ones are reported with their lateness, the schedule never moves, and the summary counts.

#include "tools/pipeline/frame_pacer.h"

#include "sim/error.h"
#include "sim/interrupt.h"

#include <gtest/gtest.h>

#include <csignal>
#include <limits>
#include <vector>

namespace depthsim::pipeline {
namespace {

// A clock that moves only when told to, or when slept on (to the exact time asked).
class FakeClock final : public PacerClock {
  public:
    explicit FakeClock(double start_s) : m_now_s(start_s) {}
    double now_s() override { return m_now_s; }
    void sleep_until(double t_s) override {
        sleeps.push_back(t_s);
        if (t_s > m_now_s) m_now_s = t_s;
    }
    void advance(double seconds) { m_now_s += seconds; }

    std::vector<double> sleeps;  // every sleep_until() argument

  private:
    double m_now_s;
};

// The times below are sums of a few binary fractions (0.25 s periods at 4 Hz, 1/8 s steps),
// exact in double, so they are compared exactly.
constexpr double kRate = 4.0;  // Hz: a frame every 0.25 s

TEST(FramePacer, TheFirstFrameStartsTheScheduleAndIsNeverLate) {
    FakeClock clock(100.0);  // any origin
    FramePacer pacer(kRate, clock);
    const PacedFrame f = pacer.release();
    EXPECT_EQ(f.index, 0);
    EXPECT_EQ(f.due_s, 0.0);
    EXPECT_EQ(f.ready_s, 0.0);
    EXPECT_EQ(f.released_s, 0.0);
    EXPECT_FALSE(f.late());
    EXPECT_EQ(f.fps(), 0.0);  // no interval yet
    EXPECT_EQ(pacer.summary().frames, 1);
    EXPECT_EQ(pacer.summary().fps(), 0.0);
}

TEST(FramePacer, AnEarlyFrameWaitsUntilExactlyItsTime) {
    FakeClock clock(100.0);
    FramePacer pacer(kRate, clock);
    pacer.release();
    clock.advance(0.125);  // ready half a period early
    const PacedFrame f = pacer.release();
    ASSERT_EQ(clock.sleeps.size(), 1u);
    EXPECT_EQ(clock.sleeps[0], 100.25);
    EXPECT_EQ(f.index, 1);
    EXPECT_EQ(f.due_s, 0.25);
    EXPECT_EQ(f.ready_s, 0.125);
    EXPECT_EQ(f.released_s, 0.25);
    EXPECT_EQ(f.interval_s, 0.25);
    EXPECT_EQ(f.fps(), kRate);
    EXPECT_FALSE(f.late());
    EXPECT_EQ(f.late_s, 0.0);
}

TEST(FramePacer, AFrameReadyExactlyWhenDueIsOnTime) {
    FakeClock clock(0.0);
    FramePacer pacer(kRate, clock);
    pacer.release();
    clock.advance(0.25);
    const PacedFrame f = pacer.release();
    EXPECT_FALSE(f.late());
    EXPECT_EQ(f.released_s, 0.25);
}

TEST(FramePacer, LateFramesAreReportedWithTheirLatenessAndTheScheduleDoesNotMove) {
    FakeClock clock(7.0);
    FramePacer pacer(kRate, clock);
    pacer.release();

    clock.advance(0.375);  // frame 1, due at 0.25: 0.125 s late
    const PacedFrame one = pacer.release();
    EXPECT_TRUE(one.late());
    EXPECT_EQ(one.late_s, 0.125);
    EXPECT_EQ(one.released_s, 0.375);  // let out at once
    EXPECT_EQ(one.interval_s, 0.375);
    EXPECT_TRUE(clock.sleeps.empty());

    clock.advance(0.125);  // frame 2 ready at 0.5, due at 0.5: on time again
    const PacedFrame two = pacer.release();
    EXPECT_FALSE(two.late());
    EXPECT_EQ(two.due_s, 0.5);
    EXPECT_EQ(two.interval_s, 0.125);
    EXPECT_EQ(two.fps(), 8.0);

    clock.advance(0.5);  // frame 3 ready at 1.0, due at 0.75: 0.25 s late
    const PacedFrame three = pacer.release();
    EXPECT_EQ(three.late_s, 0.25);

    clock.advance(0.0625);  // frame 4 ready at 1.0625, due at 1.0: 0.0625 s late
    const PacedFrame four = pacer.release();
    EXPECT_EQ(four.late_s, 0.0625);

    clock.advance(0.0625);  // frame 5 ready at 1.125, due at 1.25: waits
    const PacedFrame five = pacer.release();
    EXPECT_FALSE(five.late());
    ASSERT_EQ(clock.sleeps.size(), 1u);
    EXPECT_EQ(clock.sleeps[0], 7.0 + 1.25);

    const PaceSummary& s = pacer.summary();
    EXPECT_EQ(s.rate_hz, kRate);
    EXPECT_EQ(s.frames, 6);
    EXPECT_EQ(s.late, 3);
    EXPECT_EQ(s.worst_late_s, 0.25);
    EXPECT_EQ(s.elapsed_s, 1.25);
    EXPECT_EQ(s.fps(), 5 / 1.25);  // 5 intervals: on schedule again at the end
}

TEST(FramePacer, FramesOnTimeSustainTheRateExactly) {
    FakeClock clock(0.0);
    FramePacer pacer(kRate, clock);
    for (int k = 0; k < 9; ++k) {
        const PacedFrame f = pacer.release();
        EXPECT_FALSE(f.late()) << k;
        clock.advance(0.125);
    }
    EXPECT_EQ(pacer.summary().late, 0);
    EXPECT_EQ(pacer.summary().worst_late_s, 0.0);
    EXPECT_EQ(pacer.summary().fps(), kRate);
}

TEST(FramePacer, DueTimesComeFromTheIndexAndDoNotDrift) {
    // 30 Hz: 1/30 is inexact in binary; adding periods would drift, k / rate does not.
    FakeClock clock(0.0);
    FramePacer pacer(30.0, clock);
    PacedFrame f;
    for (int k = 0; k <= 3000; ++k) f = pacer.release();
    EXPECT_EQ(f.due_s, 3000 / 30.0);
    EXPECT_EQ(clock.sleeps.back(), 3000 / 30.0);
}

TEST(FramePacer, RefusesARateThatIsNotPositiveAndFinite) {
    FakeClock clock(0.0);
    for (double rate : {0.0, -1.0, std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::quiet_NaN()}) {
        EXPECT_THROW((FramePacer{rate, clock}), sim::InternalError) << rate;
    }
}

TEST(SteadyPacerClock, DoesNotSleepForThePastAndEndsAWaitOnASignal) {
    SteadyPacerClock clock;
    const double now = clock.now_s();
    clock.sleep_until(now - 1.0);  // at once
    EXPECT_GE(clock.now_s(), now);

    {
        const sim::InterruptHandlers handlers;
        std::raise(SIGTERM);
        EXPECT_THROW(clock.sleep_until(clock.now_s() + 3600.0), sim::Interrupted);
    }
    // Installing handlers clears the flag, so no later test in this process sees the signal.
    const sim::InterruptHandlers clear;
    EXPECT_EQ(sim::pending_interrupt(), 0);
}

}  // namespace
}  // namespace depthsim::pipeline
