#include "lightwarp/error.hpp"

#include <atomic>
#include <mutex>

namespace lw {

const char* resultName(VkResult result) {
    switch (result) {
#define LW_RESULT_CASE(name) \
    case name: return #name;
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
        default: return "VK_ERROR_UNKNOWN";
    }
}

namespace {

struct InjectedResult {
    std::mutex mutex;
    std::atomic<bool> armed{false};  // the fast path of check() reads only this
    std::string call;
    VkResult result = VK_SUCCESS;
    uint32_t skip = 0;
};

InjectedResult& injected() {
    static InjectedResult instance;
    return instance;
}

// The injected result when this check is the one chosen, else `result`.
VkResult applyInjection(VkResult result, const std::string& what) {
    InjectedResult& injection = injected();
    if (!injection.armed.load(std::memory_order_relaxed)) return result;
    std::lock_guard lock(injection.mutex);
    if (!injection.armed || what.rfind(injection.call, 0) != 0) return result;
    if (injection.skip > 0) {
        --injection.skip;
        return result;
    }
    injection.armed = false;
    return injection.result;
}

}  // namespace

void check(VkResult result, const std::string& what) {
    result = applyInjection(result, what);
    if (result != VK_SUCCESS) throw Error(what + ": " + resultName(result));
}

namespace testing {

void injectResult(const std::string& call, VkResult result, uint32_t skip) {
    InjectedResult& injection = injected();
    std::lock_guard lock(injection.mutex);
    injection.call = call;
    injection.result = result;
    injection.skip = skip;
    injection.armed = true;
}

void clearInjectedResult() {
    InjectedResult& injection = injected();
    std::lock_guard lock(injection.mutex);
    injection.armed = false;
}

}  // namespace testing

}  // namespace lw
