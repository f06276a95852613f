#include "fault_injection.hpp"

#include <charconv>
#include <cstdlib>
#include <string>
#include <utility>

#include "lightwarp/error.hpp"

namespace lw::cli {

void injectResultFromEnvironment() {
    static bool armed = false;  // once per process: a gallery renders many times
    const char* value = std::getenv("LIGHTWARP_INJECT_VK_RESULT");
    if (!value || std::exchange(armed, true)) return;
    const std::string text = value;
    const auto fail = [&] {
        throw Error(
            "LIGHTWARP_INJECT_VK_RESULT needs CALL:RESULT[:SKIP] with RESULT VK_ERROR_DEVICE_LOST, "
            "VK_ERROR_OUT_OF_DEVICE_MEMORY or VK_ERROR_OUT_OF_HOST_MEMORY, got '" +
            text + "'");
    };
    const size_t first = text.find(':');
    if (first == std::string::npos || first == 0) fail();
    const size_t second = text.find(':', first + 1);
    const std::string resultText = text.substr(first + 1, second == std::string::npos ? std::string::npos : second - first - 1);
    uint32_t skip = 0;
    if (second != std::string::npos) {
        const char* begin = text.data() + second + 1;
        const char* end = text.data() + text.size();
        const auto [last, error] = std::from_chars(begin, end, skip);
        if (error != std::errc() || last != end || begin == end) fail();
    }
    for (VkResult result : {VK_ERROR_DEVICE_LOST, VK_ERROR_OUT_OF_DEVICE_MEMORY, VK_ERROR_OUT_OF_HOST_MEMORY})
        if (resultText == resultName(result)) return testing::injectResult(text.substr(0, first), result, skip);
    fail();
}

}  // namespace lw::cli
