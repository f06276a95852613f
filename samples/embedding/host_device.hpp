#pragma once
// The host application's own Vulkan objects, created and destroyed without lightwarp:
// what an engine that embeds lightwarp already has. Errors throw std::runtime_error.
#include <atomic>
#include <cstdint>
#include <string>

#include <vulkan/vulkan.h>

namespace host {

void check(VkResult result, const char* what);

// Instance, device and one graphics + compute queue, created with exactly the features
// lightwarp's docs/embedding.md lists. `validation`: the Khronos layer with
// synchronization validation; every warning and error is printed and counted.
class Device {
public:
    explicit Device(bool validation);
    ~Device();
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;

    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    uint32_t queueFamily = 0;
    // What vkCreateDevice was given, kept so lw::ExternalDevice can point at it.
    VkPhysicalDeviceVulkan13Features features13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceVulkan12Features features12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    VkDeviceCreateInfo createInfo{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};

    uint32_t validationMessages() const { return validationMessages_.load(); }
    // Dedicated memory of a type with the `required` properties; the caller frees it.
    VkDeviceMemory allocate(const VkMemoryRequirements& requirements, VkMemoryPropertyFlags required) const;

private:
    static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                    VkDebugUtilsMessageTypeFlagsEXT types,
                                                    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    float queuePriority_ = 1.0f;
    std::atomic<uint32_t> validationMessages_{0};
};

// A 2D image with its own dedicated memory and one view.
class Image {
public:
    Image(const Device& device, uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage);
    ~Image();
    Image(const Image&) = delete;
    Image& operator=(const Image&) = delete;

    VkImage image = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
    uint32_t width, height;
    VkFormat format;
    VkImageUsageFlags usage;

private:
    VkDevice device_;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
};

// A host-visible, coherent, persistently mapped buffer.
class Buffer {
public:
    Buffer(const Device& device, VkDeviceSize size, VkBufferUsageFlags usage);
    ~Buffer();
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceSize size;
    void* mapped = nullptr;

private:
    VkDevice device_;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
};

}  // namespace host
