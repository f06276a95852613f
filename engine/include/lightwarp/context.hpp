#pragma once
// The Vulkan context: instance, physical device, device and the one queue the engine
// records on. Created headless by the engine, or wrapped around handles that a host
// application owns (see docs/embedding.md for the features it must enable).
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "lightwarp/log.hpp"

namespace lw {

struct ContextOptions {
    // Enables VK_LAYER_KHRONOS_validation with synchronization validation and counts
    // every warning and error it reports.
    bool validation = false;
    // Substring of the device name (case-insensitive) or its index in `lightwarp info`.
    // Empty: the LIGHTWARP_DEVICE environment variable, else automatic choice.
    std::string deviceName;
    // Receives every validation message (source "validation"; the layer's warnings as
    // LogLevel::Warning, its errors as LogLevel::Error), including those reported while the
    // device is destroyed (leaked objects), when the context's own counters are gone. The
    // context prints nothing itself; it counts and keeps the messages either way.
    LogCallback log;
    // Presenting to a window (the viewer): instance extensions the window system needs
    // and a function that creates the window's surface on the new instance. The context
    // then owns the surface, picks a device whose engine queue presents to it and
    // enables VK_KHR_swapchain. Unset (the default): headless.
    std::vector<std::string> instanceExtensions;
    std::function<VkSurfaceKHR(VkInstance)> createSurface;
};

// Handles a host application created; the engine uses them and never destroys them.
struct ExternalDevice {
    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    uint32_t queueFamily = 0;
    // The VkDeviceCreateInfo the device was created with, read by the constructor only
    // (its pNext chain and pEnabledFeatures): the context checks the features it needs
    // were enabled, since Vulkan cannot be asked afterwards.
    const VkDeviceCreateInfo* createInfo = nullptr;
};

struct PhysicalDeviceSummary {
    uint32_t index = 0;
    std::string name;
    std::string type;  // "discrete", "integrated", "virtual", "cpu", "other"
    std::string driver;
    uint32_t apiVersion = 0;
    bool meetsRequirements = false;
    std::string missingRequirement;  // why not, when it does not
};

std::string versionString(uint32_t apiVersion);

// One memory heap of the device and what is known of its use.
struct HeapUsage {
    VkDeviceSize size = 0;  // VkMemoryHeap::size
    bool deviceLocal = false;
    VkDeviceSize engineBytes = 0;  // held by this context's DeviceMemory objects
    // VK_EXT_memory_budget (every process's use and what this one may still use); 0 without it.
    VkDeviceSize budget = 0, usage = 0;
};

class Context {
public:
    explicit Context(const ContextOptions& options = {});
    explicit Context(const ExternalDevice& external);
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physicalDevice() const { return physicalDevice_; }
    VkDevice device() const { return device_; }
    VkQueue queue() const { return queue_; }
    uint32_t queueFamily() const { return queueFamily_; }
    // The window surface the queue presents to; VK_NULL_HANDLE when headless.
    VkSurfaceKHR surface() const { return surface_; }

    const VkPhysicalDeviceProperties& properties() const { return properties_; }
    const std::string& driverName() const { return driverName_; }
    // Nanoseconds per timestamp tick and the meaningful bits of a timestamp on the queue.
    double timestampPeriodNs() const { return properties_.limits.timestampPeriod; }
    uint32_t timestampValidBits() const { return timestampValidBits_; }
    bool timestampsSupported() const { return timestampValidBits_ > 0; }

    uint32_t findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred = 0) const;

    // Device memory: every heap with its use, and whether VK_EXT_memory_budget reports the
    // budget. DeviceMemory reserves before it allocates: reserve throws lw::Error naming
    // `name`, the size and the heap when the allocation is over maxMemoryAllocationSize, or
    // over what the heap has left (its budget when the extension is there, else its size
    // less what the engine holds), so an oversized request fails clearly instead of reaching
    // a driver that might overcommit and fail later, mid-frame.
    std::vector<HeapUsage> memoryHeaps() const;
    bool memoryBudgetSupported() const { return memoryBudget_; }
    VkDeviceSize engineDeviceMemory() const;
    void reserveDeviceMemory(uint32_t memoryType, VkDeviceSize size, const std::string& name) const;
    void releaseDeviceMemory(uint32_t memoryType, VkDeviceSize size) const;

    // Records with `record` into a fresh command buffer, submits it and waits.
    void submitAndWait(const std::function<void(VkCommandBuffer)>& record) const;
    void waitIdle() const;

    // Debug utils (no-ops when the extension is absent).
    void setObjectName(VkObjectType type, uint64_t handle, const std::string& name) const;
    template <class Handle>
    void setName(Handle handle, VkObjectType type, const std::string& name) const {
        setObjectName(type, reinterpret_cast<uint64_t>(handle), name);
    }
    void beginLabel(VkCommandBuffer cmd, const std::string& name) const;
    void endLabel(VkCommandBuffer cmd) const;

    // Validation messages (warnings and errors) since creation or the last reset.
    bool validationEnabled() const { return validationEnabled_; }
    uint32_t validationMessageCount() const { return validationCount_.load(); }
    std::vector<std::string> validationMessages() const;
    void resetValidationMessages();

    static std::vector<PhysicalDeviceSummary> listDevices();
    // Features and extensions the engine requires, one per line, for `lightwarp info`.
    static std::vector<std::string> requiredFeatures();

private:
    void destroy();
    void createInstance(const ContextOptions& options);
    void pickPhysicalDevice(const std::string& requested);
    void createDevice();
    void loadDebugFunctions();
    void readDeviceProperties();
    void onValidationMessage(LogLevel level, const char* message);
    static VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                        VkDebugUtilsMessageTypeFlagsEXT types,
                                                        const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);

    bool owned_ = true;
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkSurfaceKHR surface_ = VK_NULL_HANDLE;
    VkPhysicalDevice physicalDevice_ = VK_NULL_HANDLE;
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t queueFamily_ = 0;
    VkCommandPool oneShotPool_ = VK_NULL_HANDLE;
    mutable std::mutex oneShotMutex_;

    VkPhysicalDeviceProperties properties_{};
    VkPhysicalDeviceMemoryProperties memoryProperties_{};
    VkDeviceSize maxMemoryAllocationSize_ = 0;
    bool memoryBudget_ = false;
    mutable std::array<std::atomic<VkDeviceSize>, VK_MAX_MEMORY_HEAPS> heapBytes_{};
    std::string driverName_;
    uint32_t timestampValidBits_ = 0;

    bool validationEnabled_ = false;
    LogCallback log_;
    std::atomic<uint32_t> validationCount_{0};
    mutable std::mutex messageMutex_;
    std::vector<std::string> messages_;

    PFN_vkSetDebugUtilsObjectNameEXT setObjectName_ = nullptr;
    PFN_vkCmdBeginDebugUtilsLabelEXT cmdBeginLabel_ = nullptr;
    PFN_vkCmdEndDebugUtilsLabelEXT cmdEndLabel_ = nullptr;
};

}  // namespace lw
