#pragma once
// Stopping long work cleanly on SIGINT or SIGTERM. A command that checks for it installs
// InterruptHandlers; the signal only sets a flag, and the work throws sim::Interrupted at
// its next check (between pixel tiles, between frames), so every temporary file is removed
// as the stack unwinds and nothing partial appears under a final name. A second signal
// of the same kind ends the process at once (the default action is restored).

#include "sim/error.h"

namespace depthsim::sim {

/// Thrown at a check after SIGINT or SIGTERM arrived; `signal()` is the signal number.
/// `main()` prints where the work stopped and exits with status 128 + signal.
class Interrupted : public Error {
  public:
    Interrupted(int signal, const std::string& where) : Error(where), m_signal(signal) {}
    int signal() const { return m_signal; }

  private:
    int m_signal;
};

/// Catches SIGINT and SIGTERM while it lives, restoring the previous handlers after.
class InterruptHandlers {
  public:
    InterruptHandlers();
    ~InterruptHandlers();
    InterruptHandlers(const InterruptHandlers&) = delete;
    InterruptHandlers& operator=(const InterruptHandlers&) = delete;
};

/// The signal that arrived since the handlers were installed, or 0.
int pending_interrupt();

/// Throws Interrupted (message "interrupted by SIGTERM") if a signal arrived; cheap (one
/// relaxed atomic load), so it may be called per pixel tile.
void check_interrupt();

/// "SIGINT", "SIGTERM" or "signal N".
std::string signal_name(int signal);

}  // namespace depthsim::sim
