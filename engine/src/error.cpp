#include "lightwarp/error.hpp"

namespace lw {

const char* resultName(VkResult result) {
    switch (result) {
#define LW_RESULT_CASE(name) \
    case name:               \
        return #name;
        LW_RESULT_CASE(VK_SUCCESS)
        LW_RESULT_CASE(VK_NOT_READY)
        LW_RESULT_CASE(VK_TIMEOUT)
        LW_RESULT_CASE(VK_INCOMPLETE)
        LW_RESULT_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
        LW_RESULT_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        LW_RESULT_CASE(VK_ERROR_INITIALIZATION_FAILED)
        LW_RESULT_CASE(VK_ERROR_DEVICE_LOST)
        LW_RESULT_CASE(VK_ERROR_MEMORY_MAP_FAILED)
        LW_RESULT_CASE(VK_ERROR_LAYER_NOT_PRESENT)
        LW_RESULT_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
        LW_RESULT_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
        LW_RESULT_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
        LW_RESULT_CASE(VK_ERROR_TOO_MANY_OBJECTS)
        LW_RESULT_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
        LW_RESULT_CASE(VK_ERROR_FRAGMENTED_POOL)
        LW_RESULT_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
        LW_RESULT_CASE(VK_ERROR_SURFACE_LOST_KHR)
        LW_RESULT_CASE(VK_SUBOPTIMAL_KHR)
        LW_RESULT_CASE(VK_ERROR_OUT_OF_DATE_KHR)
#undef LW_RESULT_CASE
        default:
            return "VK_ERROR_UNKNOWN";
    }
}

void check(VkResult result, const std::string& what) {
    if (result != VK_SUCCESS) throw Error(what + ": " + resultName(result));
}

}  // namespace lw
