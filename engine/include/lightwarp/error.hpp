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

}  // namespace lw
