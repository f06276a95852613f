#include "lightwarp/context.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "lightwarp/error.hpp"

namespace lw {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

std::string lowercase(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
    return text;
}

bool listsExtension(const std::vector<VkExtensionProperties>& extensions, const char* name) {
    return std::any_of(extensions.begin(), extensions.end(),
                       [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

bool hasInstanceExtension(const char* name) {
    uint32_t count = 0;
    vkEnumerateInstanceExtensionProperties(nullptr, &count, nullptr);
    std::vector<VkExtensionProperties> extensions(count);
    vkEnumerateInstanceExtensionProperties(nullptr, &count, extensions.data());
    return listsExtension(extensions, name);
}

bool hasDeviceExtension(VkPhysicalDevice device, const char* name) {
    uint32_t count = 0;
    vkEnumerateDeviceExtensionProperties(device, nullptr, &count, nullptr);
    std::vector<VkExtensionProperties> extensions(count);
    vkEnumerateDeviceExtensionProperties(device, nullptr, &count, extensions.data());
    return listsExtension(extensions, name);
}

std::string mebibytes(VkDeviceSize bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / (1024.0 * 1024.0));
    return text;
}

bool hasLayer(const char* name) {
    uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> layers(count);
    vkEnumerateInstanceLayerProperties(&count, layers.data());
    return std::any_of(layers.begin(), layers.end(),
                       [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

const char* deviceTypeName(VkPhysicalDeviceType type) {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete";
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated";
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual";
        case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
        default: return "other";
    }
}

// Higher is preferred: a real GPU first, lavapipe (cpu) last.
int deviceTypeRank(VkPhysicalDeviceType type) {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
        case VK_PHYSICAL_DEVICE_TYPE_OTHER: return 1;
        default: return 0;
    }
}

// The queue family the engine records on: graphics and compute together (the G-buffer
// rasterizes, everything else is compute), presenting to `surface` when there is one, with
// timestamps when the device has them.
std::vector<VkQueueFamilyProperties> queueFamilies(VkPhysicalDevice device) {
    uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(device, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(device, &count, families.data());
    return families;
}

bool hasGraphicsAndCompute(const VkQueueFamilyProperties& family) {
    const VkQueueFlags needed = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    return (family.queueFlags & needed) == needed;
}

std::optional<uint32_t> findQueueFamily(VkPhysicalDevice device, VkSurfaceKHR surface = VK_NULL_HANDLE) {
    const std::vector<VkQueueFamilyProperties> families = queueFamilies(device);
    std::optional<uint32_t> withoutTimestamps;
    for (uint32_t i = 0; i < families.size(); ++i) {
        if (!hasGraphicsAndCompute(families[i])) continue;
        VkBool32 presents = VK_TRUE;
        if (surface && vkGetPhysicalDeviceSurfaceSupportKHR(device, i, surface, &presents) != VK_SUCCESS) presents = VK_FALSE;
        if (!presents) continue;
        if (families[i].timestampValidBits > 0) return i;
        if (!withoutTimestamps) withoutTimestamps = i;
    }
    return withoutTimestamps;
}

struct DeviceFeatureChain {
    VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    VkPhysicalDeviceFeatures2 core{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    DeviceFeatureChain() {
        core.pNext = &v12;
        v12.pNext = &v13;
    }
    DeviceFeatureChain(const DeviceFeatureChain&) = delete;
};

// The features the engine needs, as a device supports them or as a host enabled them.
struct EngineFeatures {
    bool synchronization2 = false, dynamicRendering = false, timelineSemaphore = false, hostQueryReset = false;
    bool storageImageWriteWithoutFormat = false;
};

std::string missingFeature(const EngineFeatures& features) {
    if (!features.synchronization2) return "synchronization2";
    if (!features.dynamicRendering) return "dynamicRendering";
    if (!features.timelineSemaphore) return "timelineSemaphore";
    if (!features.hostQueryReset) return "hostQueryReset";
    if (!features.storageImageWriteWithoutFormat) return "shaderStorageImageWriteWithoutFormat";
    return {};
}

// What a VkDeviceCreateInfo enabled: pEnabledFeatures or a VkPhysicalDeviceFeatures2 in
// its chain, and each feature through the Vulkan 1.2/1.3 structs or its own struct.
EngineFeatures enabledFeatures(const VkDeviceCreateInfo& info) {
    EngineFeatures enabled;
    if (info.pEnabledFeatures)
        enabled.storageImageWriteWithoutFormat = info.pEnabledFeatures->shaderStorageImageWriteWithoutFormat;
    for (auto* next = static_cast<const VkBaseInStructure*>(info.pNext); next; next = next->pNext) {
        switch (next->sType) {
            case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2:
                enabled.storageImageWriteWithoutFormat |=
                    reinterpret_cast<const VkPhysicalDeviceFeatures2*>(next)->features.shaderStorageImageWriteWithoutFormat;
                break;
            case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES: {
                auto* v13 = reinterpret_cast<const VkPhysicalDeviceVulkan13Features*>(next);
                enabled.synchronization2 |= bool(v13->synchronization2);
                enabled.dynamicRendering |= bool(v13->dynamicRendering);
                break;
            }
            case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES: {
                auto* v12 = reinterpret_cast<const VkPhysicalDeviceVulkan12Features*>(next);
                enabled.timelineSemaphore |= bool(v12->timelineSemaphore);
                enabled.hostQueryReset |= bool(v12->hostQueryReset);
                break;
            }
            case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SYNCHRONIZATION_2_FEATURES:
                enabled.synchronization2 |=
                    bool(reinterpret_cast<const VkPhysicalDeviceSynchronization2Features*>(next)->synchronization2);
                break;
            case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES:
                enabled.dynamicRendering |=
                    bool(reinterpret_cast<const VkPhysicalDeviceDynamicRenderingFeatures*>(next)->dynamicRendering);
                break;
            case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_TIMELINE_SEMAPHORE_FEATURES:
                enabled.timelineSemaphore |=
                    bool(reinterpret_cast<const VkPhysicalDeviceTimelineSemaphoreFeatures*>(next)->timelineSemaphore);
                break;
            case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_HOST_QUERY_RESET_FEATURES:
                enabled.hostQueryReset |=
                    bool(reinterpret_cast<const VkPhysicalDeviceHostQueryResetFeatures*>(next)->hostQueryReset);
                break;
            default: break;
        }
    }
    return enabled;
}

// Empty when the device has everything the engine needs, else what it lacks.
std::string missingRequirement(VkPhysicalDevice device, VkSurfaceKHR surface = VK_NULL_HANDLE) {
    VkPhysicalDeviceProperties properties;
    vkGetPhysicalDeviceProperties(device, &properties);
    if (properties.apiVersion < VK_API_VERSION_1_3) return "Vulkan 1.3 (device has " + versionString(properties.apiVersion) + ")";
    if (!findQueueFamily(device)) return "a queue with graphics and compute";
    if (surface && !hasDeviceExtension(device, VK_KHR_SWAPCHAIN_EXTENSION_NAME)) return VK_KHR_SWAPCHAIN_EXTENSION_NAME;
    if (surface && !findQueueFamily(device, surface)) return "a graphics and compute queue that presents to the window";
    DeviceFeatureChain features;
    vkGetPhysicalDeviceFeatures2(device, &features.core);
    return missingFeature({bool(features.v13.synchronization2), bool(features.v13.dynamicRendering),
                           bool(features.v12.timelineSemaphore), bool(features.v12.hostQueryReset),
                           bool(features.core.features.shaderStorageImageWriteWithoutFormat)});
}

std::string driverNameOf(VkPhysicalDevice device) {
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 properties{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
    vkGetPhysicalDeviceProperties2(device, &properties);
    std::string name = driver.driverName;
    if (driver.driverInfo[0] != '\0') name += std::string(" ") + driver.driverInfo;
    return name;
}

// A throwaway instance for enumerating devices without the engine's full set-up.
struct EnumerationInstance {
    VkInstance handle = VK_NULL_HANDLE;
    EnumerationInstance() {
        VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
        app.apiVersion = VK_API_VERSION_1_3;
        VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
        info.pApplicationInfo = &app;
        const char* portability = VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME;
        if (hasInstanceExtension(portability)) {
            info.enabledExtensionCount = 1;
            info.ppEnabledExtensionNames = &portability;
            info.flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
        }
        VkResult result = vkCreateInstance(&info, nullptr, &handle);
        if (result == VK_ERROR_INCOMPATIBLE_DRIVER)
            throw Error("no Vulkan driver found (install mesa-vulkan-drivers for lavapipe, or a GPU driver)");
        check(result, "vkCreateInstance");
    }
    ~EnumerationInstance() { vkDestroyInstance(handle, nullptr); }
    EnumerationInstance(const EnumerationInstance&) = delete;
    EnumerationInstance& operator=(const EnumerationInstance&) = delete;
};

std::vector<VkPhysicalDevice> physicalDevicesOf(VkInstance instance) {
    uint32_t count = 0;
    check(vkEnumeratePhysicalDevices(instance, &count, nullptr), "vkEnumeratePhysicalDevices");
    std::vector<VkPhysicalDevice> devices(count);
    check(vkEnumeratePhysicalDevices(instance, &count, devices.data()), "vkEnumeratePhysicalDevices");
    return devices;
}

PhysicalDeviceSummary summarize(VkPhysicalDevice device, uint32_t index, VkSurfaceKHR surface = VK_NULL_HANDLE) {
    VkPhysicalDeviceProperties properties;
    vkGetPhysicalDeviceProperties(device, &properties);
    PhysicalDeviceSummary summary;
    summary.index = index;
    summary.name = properties.deviceName;
    summary.type = deviceTypeName(properties.deviceType);
    summary.driver = driverNameOf(device);
    summary.apiVersion = properties.apiVersion;
    summary.missingRequirement = missingRequirement(device, surface);
    summary.meetsRequirements = summary.missingRequirement.empty();
    return summary;
}

}  // namespace

std::string versionString(uint32_t apiVersion) {
    return std::to_string(VK_API_VERSION_MAJOR(apiVersion)) + "." + std::to_string(VK_API_VERSION_MINOR(apiVersion)) + "." +
           std::to_string(VK_API_VERSION_PATCH(apiVersion));
}

std::vector<PhysicalDeviceSummary> Context::listDevices() {
    EnumerationInstance instance;
    std::vector<PhysicalDeviceSummary> summaries;
    uint32_t index = 0;
    for (VkPhysicalDevice device : physicalDevicesOf(instance.handle)) summaries.push_back(summarize(device, index++));
    return summaries;
}

std::vector<std::string> Context::requiredFeatures() {
    return {"Vulkan 1.3 instance and device",
            "one queue family with graphics + compute (timestamps used when timestampValidBits > 0)",
            "VkPhysicalDeviceVulkan13Features::synchronization2",
            "VkPhysicalDeviceVulkan13Features::dynamicRendering",
            "VkPhysicalDeviceVulkan12Features::timelineSemaphore",
            "VkPhysicalDeviceVulkan12Features::hostQueryReset",
            "VkPhysicalDeviceFeatures::shaderStorageImageWriteWithoutFormat",
            "optional: VK_EXT_debug_utils (object names, pass labels)"};
}

Context::Context(const ContextOptions& options) : log_(options.log) {
    try {
        createInstance(options);
        if (options.createSurface) {
            surface_ = options.createSurface(instance_);
            if (!surface_) throw Error("the window's Vulkan surface could not be created");
        }
        std::string requested = options.deviceName;
        if (requested.empty()) {
            if (const char* fromEnvironment = std::getenv("LIGHTWARP_DEVICE")) requested = fromEnvironment;
        }
        pickPhysicalDevice(requested);
        createDevice();
        readDeviceProperties();
    } catch (...) {
        destroy();
        throw;
    }
}

Context::Context(const ExternalDevice& external)
    : owned_(false),
      instance_(external.instance),
      physicalDevice_(external.physicalDevice),
      device_(external.device),
      queue_(external.queue),
      queueFamily_(external.queueFamily) {
    if (!instance_ || !physicalDevice_ || !device_ || !queue_)
        throw Error("external device: instance, physical device, device and queue must all be set");
    if (!external.createInfo)
        throw Error(
            "external device: createInfo must be the VkDeviceCreateInfo the device was created with "
            "(Vulkan cannot report which features a device enabled)");
    if (std::string missing = missingRequirement(physicalDevice_); !missing.empty())
        throw Error("external device lacks " + missing);
    if (const auto families = queueFamilies(physicalDevice_);
        queueFamily_ >= families.size() || !hasGraphicsAndCompute(families[queueFamily_]))
        throw Error("external device: queue family " + std::to_string(queueFamily_) + " lacks graphics and compute");
    if (std::string missing = missingFeature(enabledFeatures(*external.createInfo)); !missing.empty())
        throw Error("external device was created without " + missing + " (docs/embedding.md lists what to enable)");
    loadDebugFunctions();
    readDeviceProperties();
    VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    poolInfo.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT | VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    poolInfo.queueFamilyIndex = queueFamily_;
    check(vkCreateCommandPool(device_, &poolInfo, nullptr, &oneShotPool_), "vkCreateCommandPool");
}

Context::~Context() { destroy(); }

void Context::destroy() {
    if (device_) {
        vkDeviceWaitIdle(device_);
        if (oneShotPool_) vkDestroyCommandPool(device_, oneShotPool_, nullptr);
        oneShotPool_ = VK_NULL_HANDLE;
    }
    if (!owned_) return;
    if (device_) vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
    if (surface_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
    surface_ = VK_NULL_HANDLE;
    if (messenger_) {
        auto destroyMessenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroyMessenger) destroyMessenger(instance_, messenger_, nullptr);
        messenger_ = VK_NULL_HANDLE;
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
}

void Context::createInstance(const ContextOptions& options) {
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "lightwarp";
    app.pEngineName = "lightwarp";
    app.apiVersion = VK_API_VERSION_1_3;

    std::vector<const char*> extensions;
    std::vector<const char*> layers;
    const bool debugUtils = hasInstanceExtension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (debugUtils) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    for (const std::string& name : options.instanceExtensions) {
        if (!hasInstanceExtension(name.c_str())) throw Error("the Vulkan driver lacks instance extension " + name);
        extensions.push_back(name.c_str());
    }
    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    if (hasInstanceExtension(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME)) {
        extensions.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
        info.flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
    }

    VkValidationFeatureEnableEXT enabledValidation[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT validationFeatures{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    validationFeatures.enabledValidationFeatureCount = 1;
    validationFeatures.pEnabledValidationFeatures = enabledValidation;

    VkDebugUtilsMessengerCreateInfoEXT messengerInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messengerInfo.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messengerInfo.pfnUserCallback = &Context::debugCallback;
    messengerInfo.pUserData = this;

    if (options.validation) {
        if (!hasLayer(kValidationLayer))
            throw Error(std::string("validation requested but ") + kValidationLayer +
                        " is not installed (package vulkan-validationlayers)");
        if (!debugUtils) throw Error("validation requested but VK_EXT_debug_utils is not available");
        layers.push_back(kValidationLayer);
        validationFeatures.pNext = &messengerInfo;  // also catches messages from vkCreateInstance itself
        info.pNext = &validationFeatures;
        validationEnabled_ = true;
    }
    info.pApplicationInfo = &app;
    info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    info.enabledLayerCount = static_cast<uint32_t>(layers.size());
    info.ppEnabledLayerNames = layers.data();
    VkResult result = vkCreateInstance(&info, nullptr, &instance_);
    if (result == VK_ERROR_INCOMPATIBLE_DRIVER)
        throw Error("no Vulkan 1.3 driver found (install mesa-vulkan-drivers for lavapipe, or a GPU driver)");
    check(result, "vkCreateInstance");

    if (validationEnabled_) {
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
        if (!create) throw Error("vkCreateDebugUtilsMessengerEXT is missing");
        check(create(instance_, &messengerInfo, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
    }
}

void Context::pickPhysicalDevice(const std::string& requested) {
    std::vector<VkPhysicalDevice> devices = physicalDevicesOf(instance_);
    if (devices.empty()) throw Error("no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");

    if (!requested.empty()) {
        const std::string wanted = lowercase(requested);
        for (uint32_t i = 0; i < devices.size(); ++i) {
            PhysicalDeviceSummary summary = summarize(devices[i], i, surface_);
            if (wanted != std::to_string(i) && lowercase(summary.name).find(wanted) == std::string::npos) continue;
            if (!summary.meetsRequirements) throw Error("device '" + summary.name + "' lacks " + summary.missingRequirement);
            physicalDevice_ = devices[i];
            return;
        }
        throw Error("no Vulkan device matches '" + requested + "' (see `lightwarp info`)");
    }

    int bestRank = -1;
    std::string reasons;
    for (uint32_t i = 0; i < devices.size(); ++i) {
        PhysicalDeviceSummary summary = summarize(devices[i], i, surface_);
        if (!summary.meetsRequirements) {
            reasons += (reasons.empty() ? "" : "; ") + summary.name + " lacks " + summary.missingRequirement;
            continue;
        }
        VkPhysicalDeviceProperties properties;
        vkGetPhysicalDeviceProperties(devices[i], &properties);
        if (int rank = deviceTypeRank(properties.deviceType); rank > bestRank) {
            bestRank = rank;
            physicalDevice_ = devices[i];
        }
    }
    if (!physicalDevice_) throw Error("no Vulkan device meets the engine's requirements: " + reasons);
}

void Context::createDevice() {
    queueFamily_ = *findQueueFamily(physicalDevice_, surface_);
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queueInfo.queueFamilyIndex = queueFamily_;
    queueInfo.queueCount = 1;
    queueInfo.pQueuePriorities = &priority;

    DeviceFeatureChain features;
    features.v13.synchronization2 = VK_TRUE;
    features.v13.dynamicRendering = VK_TRUE;
    features.v12.timelineSemaphore = VK_TRUE;
    features.v12.hostQueryReset = VK_TRUE;
    features.core.features.shaderStorageImageWriteWithoutFormat = VK_TRUE;

    // The budget query only: the engine works without it.
    memoryBudget_ = hasDeviceExtension(physicalDevice_, VK_EXT_MEMORY_BUDGET_EXTENSION_NAME);

    VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    info.pNext = &features.core;
    info.queueCreateInfoCount = 1;
    info.pQueueCreateInfos = &queueInfo;
    std::vector<const char*> extensions;
    if (memoryBudget_) extensions.push_back(VK_EXT_MEMORY_BUDGET_EXTENSION_NAME);
    if (surface_) extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    info.enabledExtensionCount = uint32_t(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    check(vkCreateDevice(physicalDevice_, &info, nullptr, &device_), "vkCreateDevice");
    vkGetDeviceQueue(device_, queueFamily_, 0, &queue_);
    loadDebugFunctions();

    VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    poolInfo.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT | VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    poolInfo.queueFamilyIndex = queueFamily_;
    check(vkCreateCommandPool(device_, &poolInfo, nullptr, &oneShotPool_), "vkCreateCommandPool");
}

void Context::loadDebugFunctions() {
    setObjectName_ =
        reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(vkGetInstanceProcAddr(instance_, "vkSetDebugUtilsObjectNameEXT"));
    cmdBeginLabel_ =
        reinterpret_cast<PFN_vkCmdBeginDebugUtilsLabelEXT>(vkGetInstanceProcAddr(instance_, "vkCmdBeginDebugUtilsLabelEXT"));
    cmdEndLabel_ =
        reinterpret_cast<PFN_vkCmdEndDebugUtilsLabelEXT>(vkGetInstanceProcAddr(instance_, "vkCmdEndDebugUtilsLabelEXT"));
}

void Context::readDeviceProperties() {
    vkGetPhysicalDeviceProperties(physicalDevice_, &properties_);
    vkGetPhysicalDeviceMemoryProperties(physicalDevice_, &memoryProperties_);
    VkPhysicalDeviceVulkan11Properties v11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_PROPERTIES};
    VkPhysicalDeviceProperties2 properties2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &v11};
    vkGetPhysicalDeviceProperties2(physicalDevice_, &properties2);
    maxMemoryAllocationSize_ = v11.maxMemoryAllocationSize;
    driverName_ = driverNameOf(physicalDevice_);
    uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physicalDevice_, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(physicalDevice_, &count, families.data());
    timestampValidBits_ = queueFamily_ < count ? families[queueFamily_].timestampValidBits : 0;
}

uint32_t Context::findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred) const {
    std::optional<uint32_t> fallback;
    for (uint32_t i = 0; i < memoryProperties_.memoryTypeCount; ++i) {
        if (!(typeBits & (1u << i))) continue;
        const VkMemoryPropertyFlags flags = memoryProperties_.memoryTypes[i].propertyFlags;
        if ((flags & required) != required) continue;
        if ((flags & preferred) == preferred) return i;
        if (!fallback) fallback = i;
    }
    if (!fallback) throw Error("no memory type with the required properties");
    return *fallback;
}

std::vector<HeapUsage> Context::memoryHeaps() const {
    VkPhysicalDeviceMemoryBudgetPropertiesEXT budget{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_BUDGET_PROPERTIES_EXT};
    VkPhysicalDeviceMemoryProperties2 properties{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_PROPERTIES_2};
    if (memoryBudget_) {
        properties.pNext = &budget;
        vkGetPhysicalDeviceMemoryProperties2(physicalDevice_, &properties);
    }
    std::vector<HeapUsage> heaps(memoryProperties_.memoryHeapCount);
    for (uint32_t h = 0; h < heaps.size(); ++h) {
        heaps[h].size = memoryProperties_.memoryHeaps[h].size;
        heaps[h].deviceLocal = (memoryProperties_.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) != 0;
        heaps[h].engineBytes = heapBytes_[h].load();
        if (memoryBudget_) heaps[h].budget = budget.heapBudget[h], heaps[h].usage = budget.heapUsage[h];
    }
    return heaps;
}

VkDeviceSize Context::engineDeviceMemory() const {
    VkDeviceSize total = 0;
    for (uint32_t h = 0; h < memoryProperties_.memoryHeapCount; ++h) total += heapBytes_[h].load();
    return total;
}

void Context::reserveDeviceMemory(uint32_t memoryType, VkDeviceSize size, const std::string& name) const {
    const uint32_t heapIndex = memoryProperties_.memoryTypes[memoryType].heapIndex;
    const HeapUsage heap = memoryHeaps()[heapIndex];
    const std::string what = name + ": " + mebibytes(size) + " of device memory";
    if (maxMemoryAllocationSize_ > 0 && size > maxMemoryAllocationSize_)
        throw Error(what + " in one allocation, over the device's maxMemoryAllocationSize (" +
                    mebibytes(maxMemoryAllocationSize_) + ")");
    const VkDeviceSize left = memoryBudget_ ? (heap.budget > heap.usage ? heap.budget - heap.usage : 0)
                                            : (heap.size > heap.engineBytes ? heap.size - heap.engineBytes : 0);
    if (size > left)
        throw Error(what + ", more than heap " + std::to_string(heapIndex) + " has left: " + mebibytes(left) + " of " +
                    mebibytes(heap.size) + (memoryBudget_ ? " (VK_EXT_memory_budget)" : "") + ", " + mebibytes(heap.engineBytes) +
                    " held by the engine");
    heapBytes_[heapIndex] += size;
}

void Context::releaseDeviceMemory(uint32_t memoryType, VkDeviceSize size) const {
    heapBytes_[memoryProperties_.memoryTypes[memoryType].heapIndex] -= size;
}

void Context::submitAndWait(const std::function<void(VkCommandBuffer)>& record) const {
    std::lock_guard lock(oneShotMutex_);
    VkCommandBufferAllocateInfo allocateInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    allocateInfo.commandPool = oneShotPool_;
    allocateInfo.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    allocateInfo.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    check(vkAllocateCommandBuffers(device_, &allocateInfo, &cmd), "vkAllocateCommandBuffers");
    VkFence fence = VK_NULL_HANDLE;
    auto release = [&] {
        if (fence) vkDestroyFence(device_, fence, nullptr);
        vkFreeCommandBuffers(device_, oneShotPool_, 1, &cmd);
    };
    try {
        VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
        record(cmd);
        check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
        VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        check(vkCreateFence(device_, &fenceInfo, nullptr, &fence), "vkCreateFence");
        VkCommandBufferSubmitInfo cmdInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
        cmdInfo.commandBuffer = cmd;
        VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
        submit.commandBufferInfoCount = 1;
        submit.pCommandBufferInfos = &cmdInfo;
        check(vkQueueSubmit2(queue_, 1, &submit, fence), "vkQueueSubmit2");
        check(vkWaitForFences(device_, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    } catch (...) {
        vkQueueWaitIdle(queue_);
        release();
        throw;
    }
    release();
}

void Context::waitIdle() const { check(vkDeviceWaitIdle(device_), "vkDeviceWaitIdle"); }

void Context::setObjectName(VkObjectType type, uint64_t handle, const std::string& name) const {
    if (!setObjectName_ || handle == 0) return;
    VkDebugUtilsObjectNameInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
    info.objectType = type;
    info.objectHandle = handle;
    info.pObjectName = name.c_str();
    setObjectName_(device_, &info);
}

void Context::beginLabel(VkCommandBuffer cmd, const std::string& name) const {
    if (!cmdBeginLabel_) return;
    VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
    label.pLabelName = name.c_str();
    cmdBeginLabel_(cmd, &label);
}

void Context::endLabel(VkCommandBuffer cmd) const {
    if (cmdEndLabel_) cmdEndLabel_(cmd);
}

std::vector<std::string> Context::validationMessages() const {
    std::lock_guard lock(messageMutex_);
    return messages_;
}

void Context::resetValidationMessages() {
    std::lock_guard lock(messageMutex_);
    messages_.clear();
    validationCount_ = 0;
}

void Context::onValidationMessage(LogLevel level, const char* message) {
    ++validationCount_;
    std::lock_guard lock(messageMutex_);
    if (messages_.size() < 256) messages_.emplace_back(message);
    if (log_) log_({level, "validation", message});
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                      VkDebugUtilsMessageTypeFlagsEXT,
                                                      const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    const LogLevel level = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) != 0 ? LogLevel::Error : LogLevel::Warning;
    static_cast<Context*>(user)->onValidationMessage(level, data && data->pMessage ? data->pMessage : "(no message)");
    return VK_FALSE;
}

}  // namespace lw
