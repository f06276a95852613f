#pragma once
// SIGINT and SIGTERM while a command renders (docs/reliability.md): the first signal asks it
// to stop at the next frame boundary, write the reports of what it measured (never a partial
// image) and exit with 128 + the signal number; a second signal ends the process at once
// (the default action). Before the handlers are installed (parsing, device set-up, shader
// compilation) a signal ends the process at once: nothing has been measured, and every
// output is written atomically, so nothing partial is left.
#include <string>

namespace lw::cli {

// Installs the handlers for the rest of the process.
void stopOnInterrupt();
bool interruptRequested();
// "SIGINT" or "SIGTERM"; the exit status 128 + signal number.
std::string interruptSignalName();
int interruptExitCode();

// Thrown at a frame boundary once a signal arrived; the command catches it, writes what
// it measured and returns interruptExitCode().
struct Interrupted {};
// Throws Interrupted when a signal arrived.
void throwIfInterrupted();

}  // namespace lw::cli
