#include "validation_gate.hpp"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace lw::cli {
namespace {

std::atomic<uint32_t> seen{0};
std::mutex firstMutex;
std::string first;

void record(const LogMessage& message) {
    printDiagnostic(message);
    if (seen.fetch_add(1) > 0) return;
    std::lock_guard lock(firstMutex);
    first = message.text;
}

}  // namespace

ContextOptions gatedContextOptions(const std::string& deviceName, bool validation) {
    ContextOptions options;
    options.deviceName = deviceName;
    options.validation = validation;
    options.log = record;
    return options;
}

void printDiagnostic(const LogMessage& message) {
    std::fprintf(stderr, "lightwarp: %s: %s\n", message.source.c_str(), message.text.c_str());
}

uint32_t validationMessagesSeen() { return seen.load(); }

std::string firstValidationMessage() {
    std::lock_guard lock(firstMutex);
    return first;
}

}  // namespace lw::cli
