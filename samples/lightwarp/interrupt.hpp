#pragma once
// SIGINT and SIGTERM (docs/reliability.md). Until a command has something to keep, a signal ends
// the process at once by its default action: parsing, device set-up, graph building and shader
// compilation hold nothing worth waiting for, and every output is written atomically, so nothing
// partial is left. Once the command calls stopAtFrameBoundaries() (it renders, or has measured
// something), the first signal asks it to stop at the next frame boundary, write the reports of
// what it measured (never a partial image) and exit with 128 + the signal number; a second
// signal ends the process at once.
#include <string>

namespace lw::cli {

// Installs the handlers for the rest of the process; a signal ends it at once.
void stopOnInterrupt();
// From now on, the first signal is a request that interruptRequested() reports.
void stopAtFrameBoundaries();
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
