// `lightwarp info`: every Vulkan device, the one the engine picks, and what it uses.
#include <cstdio>

#include "commands.hpp"
#include "lightwarp/context.hpp"
#include "options.hpp"
#include "validation_gate.hpp"

namespace lw::cli {

int runInfo(const Arguments& args) {
    OptionReader options("info", args, {"--device"}, {"--help", "--validation"});
    if (options.flag("--help")) {
        std::puts(
            "usage: lightwarp info [--device NAME|INDEX] [--validation]\n"
            "  the device can also be chosen with LIGHTWARP_DEVICE");
        return 0;
    }
    std::puts("Vulkan devices:");
    for (const PhysicalDeviceSummary& device : Context::listDevices()) {
        std::printf("  [%u] %s (%s, Vulkan %s, driver %s)%s%s\n", device.index, device.name.c_str(), device.type.c_str(),
                    versionString(device.apiVersion).c_str(), device.driver.c_str(),
                    device.meetsRequirements ? "" : " - unusable: lacks ", device.missingRequirement.c_str());
    }
    Context context(gatedContextOptions(options.value("--device", ""), options.flag("--validation")));
    const auto& properties = context.properties();
    std::printf("chosen: %s\n", properties.deviceName);
    std::printf("  Vulkan %s, driver %s\n", versionString(properties.apiVersion).c_str(), context.driverName().c_str());
    std::printf("  timestamps: %s, timestampPeriod %.3f ns, %u valid bits\n", context.timestampsSupported() ? "yes" : "no",
                context.timestampPeriodNs(), context.timestampValidBits());
    std::printf("  queue family %u (graphics + compute)\n", context.queueFamily());
    std::printf("  largest image side (maxImageDimension2D): %u\n", properties.limits.maxImageDimension2D);
    const std::vector<HeapUsage> heaps = context.memoryHeaps();
    for (size_t h = 0; h < heaps.size(); ++h)
        std::printf("  memory heap %zu: %.1f MiB%s%s\n", h, double(heaps[h].size) / (1 << 20),
                    heaps[h].deviceLocal ? ", device-local" : "",
                    context.memoryBudgetSupported()
                        ? (", budget " + std::to_string(heaps[h].budget >> 20) + " MiB (VK_EXT_memory_budget)").c_str()
                        : "");
    std::printf("  validation: %s\n", context.validationEnabled() ? "on (synchronization validation)" : "off");
    std::puts("features the engine requires:");
    for (const std::string& feature : Context::requiredFeatures()) std::printf("  %s\n", feature.c_str());
    return 0;
}

}  // namespace lw::cli
