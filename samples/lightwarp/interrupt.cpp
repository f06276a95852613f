#include "interrupt.hpp"

#include <pthread.h>

#include <atomic>
#include <csignal>

namespace lw::cli {
namespace {

std::atomic<int> receivedSignal{0};
std::atomic<bool> stopsAtFrameBoundaries{false};

void restoreDefaultAction(int signal) {
    struct sigaction defaults {};
    defaults.sa_handler = SIG_DFL;
    sigemptyset(&defaults.sa_mask);
    sigaction(signal, &defaults, nullptr);
}

// Ends the process by `signal`'s default action, from inside its handler (where it is blocked).
void endBy(int signal) {
    restoreDefaultAction(signal);
    sigset_t own;
    sigemptyset(&own);
    sigaddset(&own, signal);
    pthread_sigmask(SIG_UNBLOCK, &own, nullptr);
    raise(signal);
}

extern "C" void onInterrupt(int signal) {
    if (!stopsAtFrameBoundaries.load()) endBy(signal);  // nothing to keep yet
    // The next SIGINT or SIGTERM takes the default action: the process ends at once.
    restoreDefaultAction(SIGINT);
    restoreDefaultAction(SIGTERM);
    // A second signal may reach another thread (the driver's) before the lines above ran.
    if (receivedSignal.exchange(signal) != 0) endBy(signal);
}

}  // namespace

void stopOnInterrupt() {
    struct sigaction action {};
    action.sa_handler = onInterrupt;
    sigemptyset(&action.sa_mask);
    sigaddset(&action.sa_mask, SIGINT);
    sigaddset(&action.sa_mask, SIGTERM);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
}

void stopAtFrameBoundaries() { stopsAtFrameBoundaries = true; }

bool interruptRequested() { return receivedSignal.load() != 0; }

std::string interruptSignalName() { return receivedSignal.load() == SIGTERM ? "SIGTERM" : "SIGINT"; }

int interruptExitCode() { return 128 + receivedSignal.load(); }

void throwIfInterrupted() {
    if (interruptRequested()) throw Interrupted{};
}

}  // namespace lw::cli
