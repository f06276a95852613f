#pragma once
// `--validation` as a gate: every command's contexts report their validation messages here,
// including those of the device's destruction (leaked objects), which come after the
// command's own checks; main() fails the run when any arrived.
#include <cstdint>
#include <string>

#include "lightwarp/context.hpp"

namespace lw::cli {

// Options for a context of a command: the device asked for, validation on or off, and the
// messages counted by the gate.
ContextOptions gatedContextOptions(const std::string& deviceName, bool validation);

uint32_t validationMessagesSeen();
std::string firstValidationMessage();

}  // namespace lw::cli
