#include "interrupt.hpp"

#include <pthread.h>

#include <atomic>
#include <csignal>

namespace lw::cli {
namespace {

std::atomic<int> receivedSignal{0};

extern "C" void onInterrupt(int signal) {
    struct sigaction defaults {};
    defaults.sa_handler = SIG_DFL;
    sigemptyset(&defaults.sa_mask);
    // The next SIGINT or SIGTERM takes the default action: the process ends at once.
    sigaction(SIGINT, &defaults, nullptr);
    sigaction(SIGTERM, &defaults, nullptr);
    // A second signal may reach another thread (the driver's) before the line above ran:
    // the handler then ends the process itself, by the default action of that signal.
    if (receivedSignal.exchange(signal) != 0) {
        sigset_t own;
        sigemptyset(&own);
        sigaddset(&own, signal);
        pthread_sigmask(SIG_UNBLOCK, &own, nullptr);
        raise(signal);
    }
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

bool interruptRequested() { return receivedSignal.load() != 0; }

std::string interruptSignalName() { return receivedSignal.load() == SIGTERM ? "SIGTERM" : "SIGINT"; }

int interruptExitCode() { return 128 + receivedSignal.load(); }

void throwIfInterrupted() {
    if (interruptRequested()) throw Interrupted{};
}

}  // namespace lw::cli
