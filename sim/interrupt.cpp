#include "sim/interrupt.h"

#include <fmt/format.h>

#include <atomic>
#include <csignal>

namespace depthsim::sim {

namespace {

// Lock-free, so writing it is async-signal-safe.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_signal(int signal) {
    g_signal.store(signal, std::memory_order_relaxed);
    std::signal(signal, SIG_DFL);  // a second signal ends the process at once
}

struct sigaction g_previous_int;
struct sigaction g_previous_term;

}  // namespace

InterruptHandlers::InterruptHandlers() {
    g_signal.store(0, std::memory_order_relaxed);
    struct sigaction action {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    sigaction(SIGINT, &action, &g_previous_int);
    sigaction(SIGTERM, &action, &g_previous_term);
}

InterruptHandlers::~InterruptHandlers() {
    sigaction(SIGINT, &g_previous_int, nullptr);
    sigaction(SIGTERM, &g_previous_term, nullptr);
}

int pending_interrupt() { return g_signal.load(std::memory_order_relaxed); }

void check_interrupt() {
    const int signal = pending_interrupt();
    if (signal != 0) throw Interrupted(signal, "interrupted by " + signal_name(signal));
}

std::string signal_name(int signal) {
    switch (signal) {
        case SIGINT:
            return "SIGINT";
        case SIGTERM:
            return "SIGTERM";
        default:
            return fmt::format("signal {}", signal);
    }
}

}  // namespace depthsim::sim
