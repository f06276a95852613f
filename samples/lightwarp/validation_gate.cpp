#include "validation_gate.hpp"

#include <atomic>
#include <mutex>

namespace lw::cli {
namespace {

std::atomic<uint32_t> seen{0};
std::mutex firstMutex;
std::string first;

void record(const std::string& message) {
    if (seen.fetch_add(1) > 0) return;
    std::lock_guard lock(firstMutex);
    first = message;
}

}  // namespace

ContextOptions gatedContextOptions(const std::string& deviceName, bool validation) {
    ContextOptions options;
    options.deviceName = deviceName;
    options.validation = validation;
    options.onValidationMessage = record;
    return options;
}

uint32_t validationMessagesSeen() { return seen.load(); }

std::string firstValidationMessage() {
    std::lock_guard lock(firstMutex);
    return first;
}

}  // namespace lw::cli
