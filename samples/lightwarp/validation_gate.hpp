#pragma once
// `--validation` as a gate: every command's contexts report their validation messages here,
// including those of the device's destruction (leaked objects), which come after the
// command's own checks; main() fails the run when any arrived. Also the program's one place
// that prints the library's diagnostics (validation messages, loader notes) to stderr.
#include <cstdint>
#include <string>

#include "lightwarp/context.hpp"

namespace lw::cli {

// Options for a context of a command: the device asked for, validation on or off, and the
// messages printed and counted by the gate.
ContextOptions gatedContextOptions(const std::string& deviceName, bool validation);

// Prints "lightwarp: <source>: <text>" to stderr: the log callback for everything else
// the library reports (loadModel's notes).
void printDiagnostic(const LogMessage& message);

uint32_t validationMessagesSeen();
std::string firstValidationMessage();

}  // namespace lw::cli
