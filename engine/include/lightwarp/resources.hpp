#pragma once
// GPU buffers and images with RAII ownership.
//
// Allocation strategy (docs/render_graph.md, "Memory"): a resource the application creates owns one
// dedicated VkDeviceMemory; the render graph creates its transients unbound and places
// them in a few large blocks it owns, aliasing those whose lifetimes do not overlap.
// Vulkan implementations allow thousands of allocations, and the engine's resources are
// few and large, so a general sub-allocator would add complexity without benefit.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace lw {

class Context;

// One VkDeviceMemory, freed on destruction. Every allocation is counted by the context, which
// refuses one its heap cannot hold before asking the driver (Context::reserveDeviceMemory).
class DeviceMemory {
public:
    DeviceMemory() = default;
    DeviceMemory(const Context& context, VkMemoryRequirements requirements, VkMemoryPropertyFlags required,
                 const std::string& name);
    ~DeviceMemory();
    DeviceMemory(DeviceMemory&& other) noexcept;
    DeviceMemory& operator=(DeviceMemory&& other) noexcept;

    VkDeviceMemory handle() const { return memory_; }
    VkDeviceSize size() const { return size_; }
    // Host pointer of host-visible memory (persistently mapped), else null.
    void* mapped() const { return mapped_; }

private:
    void release();
    const Context* context_ = nullptr;
    uint32_t memoryType_ = 0;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkDeviceSize size_ = 0;
    void* mapped_ = nullptr;
};

enum class MemoryLocation { Device, HostVisible };

struct BufferDesc {
    VkDeviceSize size = 0;
    VkBufferUsageFlags usage = 0;
    MemoryLocation location = MemoryLocation::Device;
};

class Buffer {
public:
    Buffer() = default;
    // Creates the buffer with its own memory.
    Buffer(const Context& context, const BufferDesc& desc, const std::string& name);
    // Creates the buffer unbound; bind() places it in memory owned elsewhere.
    static Buffer unbound(const Context& context, const BufferDesc& desc, const std::string& name);
    // What unbound() creates; throws lw::Error naming the buffer when it cannot be made.
    static VkBufferCreateInfo createInfo(const BufferDesc& desc, const std::string& name);
    ~Buffer();
    Buffer(Buffer&& other) noexcept;
    Buffer& operator=(Buffer&& other) noexcept;

    void bind(VkDeviceMemory memory, VkDeviceSize offset);
    VkMemoryRequirements memoryRequirements() const;

    VkBuffer handle() const { return buffer_; }
    const BufferDesc& desc() const { return desc_; }
    VkDeviceSize size() const { return desc_.size; }
    const std::string& name() const { return name_; }
    void* mapped() const { return memory_.mapped(); }

private:
    void release();
    VkDevice device_ = VK_NULL_HANDLE;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    DeviceMemory memory_;
    BufferDesc desc_;
    std::string name_;
};

struct ImageDesc {
    uint32_t width = 1;
    uint32_t height = 1;
    VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
    VkImageUsageFlags usage = 0;
    uint32_t mipLevels = 1;
};

// Bytes per texel of the uncompressed color and depth formats the engine uses.
uint32_t formatTexelSize(VkFormat format);
bool isDepthFormat(VkFormat format);
const char* formatName(VkFormat format);
// Number of mips of a full chain down to 1x1.
uint32_t fullMipCount(uint32_t width, uint32_t height);

class Image {
public:
    Image() = default;
    Image(const Context& context, const ImageDesc& desc, const std::string& name);
    static Image unbound(const Context& context, const ImageDesc& desc, const std::string& name);
    // An image a host application created and bound (for RenderGraph::importImage): the
    // Image makes and owns its views, never the VkImage or its memory. `desc` must say
    // how the host created it (size, format, usage, mip levels).
    static Image wrap(const Context& context, VkImage image, const ImageDesc& desc, const std::string& name);
    // What unbound() creates; throws lw::Error naming the image when the device cannot make it.
    static VkImageCreateInfo createInfo(const Context& context, const ImageDesc& desc, const std::string& name);
    ~Image();
    Image(Image&& other) noexcept;
    Image& operator=(Image&& other) noexcept;

    // Binds memory and creates the views.
    void bind(VkDeviceMemory memory, VkDeviceSize offset);
    VkMemoryRequirements memoryRequirements() const;

    VkImage handle() const { return image_; }
    // View of every mip level.
    VkImageView view() const { return view_; }
    // View of one mip level (storage images bind one level).
    VkImageView mipView(uint32_t level) const { return mipViews_.at(level); }
    const ImageDesc& desc() const { return desc_; }
    uint32_t width() const { return desc_.width; }
    uint32_t height() const { return desc_.height; }
    VkFormat format() const { return desc_.format; }
    const std::string& name() const { return name_; }
    VkImageAspectFlags aspect() const;

private:
    void createViews();
    void release();
    const Context* context_ = nullptr;
    VkImage image_ = VK_NULL_HANDLE;
    bool ownsImage_ = true;
    VkImageView view_ = VK_NULL_HANDLE;
    std::vector<VkImageView> mipViews_;
    DeviceMemory memory_;
    ImageDesc desc_;
    std::string name_;
};

class Sampler {
public:
    Sampler() = default;
    // Linear filtering, trilinear mips; `repeatU` wraps u (lat-long maps), else clamps.
    Sampler(const Context& context, bool linear, bool repeatU, const std::string& name);
    Sampler(const Context& context, bool linear, VkSamplerAddressMode u, VkSamplerAddressMode v, const std::string& name);
    ~Sampler();
    Sampler(Sampler&& other) noexcept;
    Sampler& operator=(Sampler&& other) noexcept;
    VkSampler handle() const { return sampler_; }

private:
    VkDevice device_ = VK_NULL_HANDLE;
    VkSampler sampler_ = VK_NULL_HANDLE;
};

// Staging transfers, each a blocking submit: for set-up and tests, not per frame.
void uploadBuffer(const Context& context, const Buffer& buffer, std::span<const std::byte> bytes);
std::vector<std::byte> readBuffer(const Context& context, const Buffer& buffer);
// Uploads mip 0 (tightly packed rows) and leaves the image in `finalLayout`.
void uploadImage(const Context& context, const Image& image, std::span<const std::byte> texels, VkImageLayout finalLayout);
// Reads one mip level of an image that is in `currentLayout`; the layout is restored.
std::vector<std::byte> readImage(const Context& context, const Image& image, VkImageLayout currentLayout, uint32_t mipLevel = 0);

template <class T>
std::span<const std::byte> asBytes(const std::vector<T>& values) {
    return std::as_bytes(std::span<const T>(values));
}
template <class T>
std::vector<T> fromBytes(const std::vector<std::byte>& bytes) {
    std::vector<T> values(bytes.size() / sizeof(T));
    std::memcpy(values.data(), bytes.data(), values.size() * sizeof(T));
    return values;
}

}  // namespace lw
