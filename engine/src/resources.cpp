#include "lightwarp/resources.hpp"

#include <algorithm>
#include <cstring>
#include <utility>

#include "lightwarp/barriers.hpp"
#include "lightwarp/context.hpp"
#include "lightwarp/error.hpp"

namespace lw {

DeviceMemory::DeviceMemory(const Context& context, VkMemoryRequirements requirements, VkMemoryPropertyFlags required,
                           const std::string& name)
    : size_(requirements.size) {
    VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = requirements.size;
    // Readback memory prefers cached memory: the CPU reads it.
    const VkMemoryPropertyFlags preferred =
        (required & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) ? VK_MEMORY_PROPERTY_HOST_CACHED_BIT : 0;
    info.memoryTypeIndex = context.findMemoryType(requirements.memoryTypeBits, required, preferred);
    context.reserveDeviceMemory(info.memoryTypeIndex, size_, name);
    context_ = &context;
    memoryType_ = info.memoryTypeIndex;
    try {
        // release() frees what was allocated when a check fails (an injected result, a failed map).
        const VkResult allocated = vkAllocateMemory(context.device(), &info, nullptr, &memory_);
        check(allocated, "allocating " + std::to_string(size_) + " bytes for " + name);
        context.setName(memory_, VK_OBJECT_TYPE_DEVICE_MEMORY, name);
        if (required & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT)
            check(vkMapMemory(context.device(), memory_, 0, VK_WHOLE_SIZE, 0, &mapped_), "mapping memory of " + name);
    } catch (...) {
        release();
        throw;
    }
}

DeviceMemory::~DeviceMemory() { release(); }

DeviceMemory::DeviceMemory(DeviceMemory&& other) noexcept
    : context_(std::exchange(other.context_, nullptr)),
      memoryType_(other.memoryType_),
      memory_(std::exchange(other.memory_, VK_NULL_HANDLE)),
      size_(other.size_),
      mapped_(std::exchange(other.mapped_, nullptr)) {}

DeviceMemory& DeviceMemory::operator=(DeviceMemory&& other) noexcept {
    if (this != &other) {
        release();
        context_ = std::exchange(other.context_, nullptr);
        memoryType_ = other.memoryType_;
        memory_ = std::exchange(other.memory_, VK_NULL_HANDLE);
        size_ = other.size_;
        mapped_ = std::exchange(other.mapped_, nullptr);
    }
    return *this;
}

void DeviceMemory::release() {
    if (context_) {
        if (memory_) vkFreeMemory(context_->device(), memory_, nullptr);  // unmaps implicitly
        context_->releaseDeviceMemory(memoryType_, size_);
    }
    context_ = nullptr;
    memory_ = VK_NULL_HANDLE;
    mapped_ = nullptr;
}

namespace {

VkMemoryPropertyFlags requiredProperties(MemoryLocation location) {
    return location == MemoryLocation::HostVisible ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                                                   : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
}

}  // namespace

VkBufferCreateInfo Buffer::createInfo(const BufferDesc& desc, const std::string& name) {
    if (desc.size == 0) throw Error("buffer '" + name + "' has size 0");
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = desc.size;
    info.usage = desc.usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    return info;
}

Buffer Buffer::unbound(const Context& context, const BufferDesc& desc, const std::string& name) {
    const VkBufferCreateInfo info = createInfo(desc, name);
    Buffer buffer;
    buffer.device_ = context.device();
    buffer.desc_ = desc;
    buffer.name_ = name;
    check(vkCreateBuffer(buffer.device_, &info, nullptr, &buffer.buffer_), "creating buffer '" + name + "'");
    context.setName(buffer.buffer_, VK_OBJECT_TYPE_BUFFER, name);
    return buffer;
}

Buffer::Buffer(const Context& context, const BufferDesc& desc, const std::string& name) {
    *this = unbound(context, desc, name);
    try {
        memory_ = DeviceMemory(context, memoryRequirements(), requiredProperties(desc.location), name);
        bind(memory_.handle(), 0);
    } catch (...) {
        release();  // a throwing constructor runs no destructor
        throw;
    }
}

Buffer::~Buffer() { release(); }

Buffer::Buffer(Buffer&& other) noexcept { *this = std::move(other); }

Buffer& Buffer::operator=(Buffer&& other) noexcept {
    if (this != &other) {
        release();
        device_ = other.device_;
        buffer_ = std::exchange(other.buffer_, VK_NULL_HANDLE);
        memory_ = std::move(other.memory_);
        desc_ = other.desc_;
        name_ = std::move(other.name_);
    }
    return *this;
}

void Buffer::release() {
    if (buffer_) vkDestroyBuffer(device_, buffer_, nullptr);
    buffer_ = VK_NULL_HANDLE;
    memory_ = DeviceMemory();
}

void Buffer::bind(VkDeviceMemory memory, VkDeviceSize offset) {
    check(vkBindBufferMemory(device_, buffer_, memory, offset), "binding memory of buffer '" + name_ + "'");
}

VkMemoryRequirements Buffer::memoryRequirements() const {
    VkMemoryRequirements requirements;
    vkGetBufferMemoryRequirements(device_, buffer_, &requirements);
    return requirements;
}

uint32_t formatTexelSize(VkFormat format) {
    switch (format) {
        case VK_FORMAT_R8_UNORM: return 1;
        case VK_FORMAT_R8G8_UNORM: return 2;
        case VK_FORMAT_R16_SFLOAT: return 2;
        case VK_FORMAT_R8G8B8A8_UNORM:
        case VK_FORMAT_R8G8B8A8_SRGB:
        case VK_FORMAT_B8G8R8A8_UNORM:
        case VK_FORMAT_B8G8R8A8_SRGB:
        case VK_FORMAT_R16G16_SFLOAT:
        case VK_FORMAT_R32_SFLOAT:
        case VK_FORMAT_R32_UINT:
        case VK_FORMAT_D32_SFLOAT: return 4;
        case VK_FORMAT_R16G16B16A16_SFLOAT:
        case VK_FORMAT_R32G32_SFLOAT: return 8;
        case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
        default: throw Error(std::string("unsupported image format ") + formatName(format));
    }
}

bool isDepthFormat(VkFormat format) { return format == VK_FORMAT_D32_SFLOAT; }

const char* formatName(VkFormat format) {
    switch (format) {
        case VK_FORMAT_R8_UNORM: return "r8";
        case VK_FORMAT_R8G8_UNORM: return "rg8";
        case VK_FORMAT_R16_SFLOAT: return "r16f";
        case VK_FORMAT_R8G8B8A8_UNORM: return "rgba8";
        case VK_FORMAT_R8G8B8A8_SRGB: return "rgba8_srgb";
        case VK_FORMAT_B8G8R8A8_UNORM: return "bgra8";
        case VK_FORMAT_B8G8R8A8_SRGB: return "bgra8_srgb";
        case VK_FORMAT_R16G16_SFLOAT: return "rg16f";
        case VK_FORMAT_R32_SFLOAT: return "r32f";
        case VK_FORMAT_R32_UINT: return "r32ui";
        case VK_FORMAT_D32_SFLOAT: return "d32f";
        case VK_FORMAT_R16G16B16A16_SFLOAT: return "rgba16f";
        case VK_FORMAT_R32G32_SFLOAT: return "rg32f";
        case VK_FORMAT_R32G32B32A32_SFLOAT: return "rgba32f";
        default: return "unknown-format";
    }
}

uint32_t fullMipCount(uint32_t width, uint32_t height) {
    uint32_t levels = 1;
    for (uint32_t size = std::max(width, height); size > 1; size /= 2) ++levels;
    return levels;
}

VkImageCreateInfo Image::createInfo(const Context& context, const ImageDesc& desc, const std::string& name) {
    if (desc.width == 0 || desc.height == 0) throw Error("image '" + name + "' has an empty extent");
    const uint32_t maxExtent = context.properties().limits.maxImageDimension2D;
    if (desc.width > maxExtent || desc.height > maxExtent)
        throw Error("image '" + name + "' is " + std::to_string(desc.width) + "x" + std::to_string(desc.height) +
                    ", over the device limit " + std::to_string(maxExtent));
    formatTexelSize(desc.format);  // rejects formats the engine does not handle
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = desc.format;
    info.extent = {desc.width, desc.height, 1};
    info.mipLevels = desc.mipLevels;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = desc.usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkImageFormatProperties formatProperties;
    if (vkGetPhysicalDeviceImageFormatProperties(context.physicalDevice(), info.format, info.imageType, info.tiling, info.usage,
                                                 0, &formatProperties) != VK_SUCCESS)
        throw Error("image '" + name + "': format " + formatName(desc.format) +
                    " does not support the requested usage on this device");
    // The base level's bytes bound the image's size from below: enough to catch an oversized
    // request before vkCreateImage (validation reports it there; drivers may fail later).
    const VkDeviceSize baseBytes = VkDeviceSize(desc.width) * desc.height * formatTexelSize(desc.format);
    if (baseBytes > formatProperties.maxResourceSize)
        throw Error("image '" + name + "' is " + std::to_string(desc.width) + "x" + std::to_string(desc.height) + " " +
                    formatName(desc.format) + ", " + std::to_string(baseBytes >> 20) + " MiB: over the device's largest " +
                    formatName(desc.format) + " image, maxResourceSize " +
                    std::to_string(formatProperties.maxResourceSize >> 20) + " MiB");
    return info;
}

Image Image::unbound(const Context& context, const ImageDesc& desc, const std::string& name) {
    const VkImageCreateInfo info = createInfo(context, desc, name);
    Image image;
    image.context_ = &context;
    image.desc_ = desc;
    image.name_ = name;
    check(vkCreateImage(context.device(), &info, nullptr, &image.image_), "creating image '" + name + "'");
    context.setName(image.image_, VK_OBJECT_TYPE_IMAGE, name);
    return image;
}

Image Image::wrap(const Context& context, VkImage handle, const ImageDesc& desc, const std::string& name) {
    if (!handle) throw Error("wrapping image '" + name + "': null VkImage");
    Image image;
    image.context_ = &context;
    image.image_ = handle;
    image.ownsImage_ = false;
    image.desc_ = desc;
    image.name_ = name;
    image.createViews();
    return image;
}

Image::Image(const Context& context, const ImageDesc& desc, const std::string& name) {
    *this = unbound(context, desc, name);
    try {
        memory_ = DeviceMemory(context, memoryRequirements(), VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, name);
        bind(memory_.handle(), 0);
    } catch (...) {
        release();  // a throwing constructor runs no destructor
        throw;
    }
}

Image::~Image() { release(); }

Image::Image(Image&& other) noexcept { *this = std::move(other); }

Image& Image::operator=(Image&& other) noexcept {
    if (this != &other) {
        release();
        context_ = other.context_;
        image_ = std::exchange(other.image_, VK_NULL_HANDLE);
        ownsImage_ = other.ownsImage_;
        view_ = std::exchange(other.view_, VK_NULL_HANDLE);
        mipViews_ = std::move(other.mipViews_);
        other.mipViews_.clear();
        memory_ = std::move(other.memory_);
        desc_ = other.desc_;
        name_ = std::move(other.name_);
    }
    return *this;
}

void Image::release() {
    if (!context_) return;
    VkDevice device = context_->device();
    for (VkImageView mipView : mipViews_)
        if (mipView != view_) vkDestroyImageView(device, mipView, nullptr);
    mipViews_.clear();
    if (view_) vkDestroyImageView(device, view_, nullptr);
    view_ = VK_NULL_HANDLE;
    if (image_ && ownsImage_) vkDestroyImage(device, image_, nullptr);
    image_ = VK_NULL_HANDLE;
    memory_ = DeviceMemory();
}

VkImageAspectFlags Image::aspect() const {
    return isDepthFormat(desc_.format) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
}

void Image::bind(VkDeviceMemory memory, VkDeviceSize offset) {
    check(vkBindImageMemory(context_->device(), image_, memory, offset), "binding memory of image '" + name_ + "'");
    createViews();
}

VkMemoryRequirements Image::memoryRequirements() const {
    VkMemoryRequirements requirements;
    vkGetImageMemoryRequirements(context_->device(), image_, &requirements);
    return requirements;
}

void Image::createViews() {
    VkImageViewCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    info.image = image_;
    info.viewType = VK_IMAGE_VIEW_TYPE_2D;
    info.format = desc_.format;
    info.subresourceRange = {aspect(), 0, desc_.mipLevels, 0, 1};
    check(vkCreateImageView(context_->device(), &info, nullptr, &view_), "creating view of image '" + name_ + "'");
    context_->setName(view_, VK_OBJECT_TYPE_IMAGE_VIEW, name_);
    if (desc_.mipLevels == 1) {
        mipViews_ = {view_};
        return;
    }
    for (uint32_t level = 0; level < desc_.mipLevels; ++level) {
        info.subresourceRange = {aspect(), level, 1, 0, 1};
        VkImageView mipView = VK_NULL_HANDLE;
        check(vkCreateImageView(context_->device(), &info, nullptr, &mipView), "creating mip view of '" + name_ + "'");
        mipViews_.push_back(mipView);
    }
}

Sampler::Sampler(const Context& context, bool linear, bool repeatU, const std::string& name)
    : Sampler(context, linear, repeatU ? VK_SAMPLER_ADDRESS_MODE_REPEAT : VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
              VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, name) {}

Sampler::Sampler(const Context& context, bool linear, VkSamplerAddressMode u, VkSamplerAddressMode v, const std::string& name)
    : device_(context.device()) {
    VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.magFilter = info.minFilter = linear ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
    info.mipmapMode = linear ? VK_SAMPLER_MIPMAP_MODE_LINEAR : VK_SAMPLER_MIPMAP_MODE_NEAREST;
    info.addressModeU = u;
    info.addressModeV = v;
    info.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    info.maxLod = VK_LOD_CLAMP_NONE;
    check(vkCreateSampler(device_, &info, nullptr, &sampler_), "creating sampler '" + name + "'");
    context.setName(sampler_, VK_OBJECT_TYPE_SAMPLER, name);
}

Sampler::~Sampler() {
    if (sampler_) vkDestroySampler(device_, sampler_, nullptr);
}

Sampler::Sampler(Sampler&& other) noexcept : device_(other.device_), sampler_(std::exchange(other.sampler_, VK_NULL_HANDLE)) {}

Sampler& Sampler::operator=(Sampler&& other) noexcept {
    if (this != &other) {
        if (sampler_) vkDestroySampler(device_, sampler_, nullptr);
        device_ = other.device_;
        sampler_ = std::exchange(other.sampler_, VK_NULL_HANDLE);
    }
    return *this;
}

namespace {

Buffer makeStaging(const Context& context, VkDeviceSize size, VkBufferUsageFlags usage, const std::string& name) {
    return Buffer(context, {size, usage, MemoryLocation::HostVisible}, name);
}

constexpr ImageAccessState kTransferWrite{VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                          VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL};
constexpr ImageAccessState kTransferRead{VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                                         VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL};

// The widest state a layout may be left in for the engine's later users.
ImageAccessState anyUseIn(VkImageLayout layout) {
    return {VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT, layout};
}

VkBufferImageCopy mipCopy(const Image& image, uint32_t mipLevel) {
    VkBufferImageCopy region{};
    region.imageSubresource = {image.aspect(), mipLevel, 0, 1};
    region.imageExtent = {std::max(1u, image.width() >> mipLevel), std::max(1u, image.height() >> mipLevel), 1};
    return region;
}

}  // namespace

void uploadBuffer(const Context& context, const Buffer& buffer, std::span<const std::byte> bytes) {
    if (bytes.size() > buffer.size())
        throw Error("upload of " + std::to_string(bytes.size()) + " bytes overflows buffer '" + buffer.name() + "'");
    if (bytes.empty()) return;
    Buffer staging = makeStaging(context, bytes.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, buffer.name() + " (staging)");
    std::memcpy(staging.mapped(), bytes.data(), bytes.size());
    context.submitAndWait([&](VkCommandBuffer cmd) {
        VkBufferCopy region{0, 0, bytes.size()};
        vkCmdCopyBuffer(cmd, staging.handle(), buffer.handle(), 1, &region);
        VkMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
        barrier.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
        barrier.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        barrier.dstStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        barrier.dstAccessMask = VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT;
        pipelineBarrier(cmd, nullptr, 0, &barrier, 1);
    });
}

std::vector<std::byte> readBuffer(const Context& context, const Buffer& buffer) {
    Buffer staging = makeStaging(context, buffer.size(), VK_BUFFER_USAGE_TRANSFER_DST_BIT, buffer.name() + " (readback)");
    context.submitAndWait([&](VkCommandBuffer cmd) {
        VkMemoryBarrier2 before{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
        before.srcStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        before.srcAccessMask = VK_ACCESS_2_MEMORY_WRITE_BIT;
        before.dstStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
        before.dstAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT;
        pipelineBarrier(cmd, nullptr, 0, &before, 1);
        VkBufferCopy region{0, 0, buffer.size()};
        vkCmdCopyBuffer(cmd, buffer.handle(), staging.handle(), 1, &region);
        VkMemoryBarrier2 after{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
        after.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
        after.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        after.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
        after.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
        pipelineBarrier(cmd, nullptr, 0, &after, 1);
    });
    std::vector<std::byte> bytes(buffer.size());
    std::memcpy(bytes.data(), staging.mapped(), bytes.size());
    return bytes;
}

void uploadImage(const Context& context, const Image& image, std::span<const std::byte> texels, VkImageLayout finalLayout) {
    const size_t expected = size_t(image.width()) * image.height() * formatTexelSize(image.format());
    if (texels.size() != expected)
        throw Error("upload to image '" + image.name() + "' has " + std::to_string(texels.size()) + " bytes, expected " +
                    std::to_string(expected));
    Buffer staging = makeStaging(context, texels.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, image.name() + " (staging)");
    std::memcpy(staging.mapped(), texels.data(), texels.size());
    context.submitAndWait([&](VkCommandBuffer cmd) {
        VkImageMemoryBarrier2 toTransfer = imageBarrier(image.handle(), image.aspect(), {}, kTransferWrite);
        pipelineBarrier(cmd, &toTransfer, 1);
        VkBufferImageCopy region = mipCopy(image, 0);
        vkCmdCopyBufferToImage(cmd, staging.handle(), image.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        VkImageMemoryBarrier2 toFinal = imageBarrier(image.handle(), image.aspect(), kTransferWrite, anyUseIn(finalLayout));
        pipelineBarrier(cmd, &toFinal, 1);
    });
}

std::vector<std::byte> readImage(const Context& context, const Image& image, VkImageLayout currentLayout, uint32_t mipLevel) {
    if (mipLevel >= image.desc().mipLevels) throw Error("image '" + image.name() + "' has no mip " + std::to_string(mipLevel));
    VkBufferImageCopy region = mipCopy(image, mipLevel);
    const VkDeviceSize size =
        VkDeviceSize(region.imageExtent.width) * region.imageExtent.height * formatTexelSize(image.format());
    Buffer staging = makeStaging(context, size, VK_BUFFER_USAGE_TRANSFER_DST_BIT, image.name() + " (readback)");
    context.submitAndWait([&](VkCommandBuffer cmd) {
        VkImageMemoryBarrier2 toTransfer =
            imageBarrier(image.handle(), image.aspect(), anyUseIn(currentLayout), kTransferRead, mipLevel, 1);
        pipelineBarrier(cmd, &toTransfer, 1);
        vkCmdCopyImageToBuffer(cmd, image.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.handle(), 1, &region);
        VkImageMemoryBarrier2 back =
            imageBarrier(image.handle(), image.aspect(), kTransferRead, anyUseIn(currentLayout), mipLevel, 1);
        VkMemoryBarrier2 toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
        toHost.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
        toHost.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        toHost.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
        toHost.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
        pipelineBarrier(cmd, &back, 1, &toHost, 1);
    });
    std::vector<std::byte> bytes(size);
    std::memcpy(bytes.data(), staging.mapped(), bytes.size());
    return bytes;
}

}  // namespace lw
