#pragma once
// Errors travel as exceptions carrying their context up to the program, which prints
// the message as one line and exits non-zero.
#include <stdexcept>
#include <string>

#include <vulkan/vulkan.h>

namespace lw {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Text of a VkResult ("VK_ERROR_OUT_OF_DEVICE_MEMORY").
const char* resultName(VkResult result);

// Throws lw::Error("<what>: <VkResult name>") unless result is VK_SUCCESS.
void check(VkResult result, const std::string& what);

// Test-only fault injection (docs/reliability.md): the next check() whose `what` starts
// with `call`, after `skip` such checks have passed, sees `result` instead of the call's
// own, once. It exercises the error paths of results a healthy device never returns
// (VK_ERROR_DEVICE_LOST, VK_ERROR_OUT_OF_DEVICE_MEMORY). One injection at a time; the
// call itself has run, so its handle (if any) is the caller's to release.
namespace testing {
void injectResult(const std::string& call, VkResult result, uint32_t skip = 0);
void clearInjectedResult();
}  // namespace testing

}  // namespace lw
