#pragma once
// The window's swapchain: images, the render pass the UI draws in, the semaphores of
// acquire and present. Recreated on resize and when the surface reports it out of date;
// a zero-size framebuffer (minimized) leaves it without images until the next resize.
#include <cstdint>
#include <optional>
#include <vector>

#include <vulkan/vulkan.h>

namespace lw {
class Context;
}

namespace lw::view {

class Swapchain {
public:
    Swapchain(const Context& context, uint32_t framesInFlight);
    ~Swapchain();
    Swapchain(const Swapchain&) = delete;
    Swapchain& operator=(const Swapchain&) = delete;

    // (Re)creates the images for a framebuffer of width x height; nothing may be in
    // flight. Returns false, with no images, for a zero-size framebuffer.
    bool recreate(uint32_t width, uint32_t height);
    bool usable() const { return swapchain_ != VK_NULL_HANDLE; }

    // The next image, its acquire semaphore being that of frame slot `slot` (whose last
    // frame has completed); nullopt when the swapchain is out of date.
    std::optional<uint32_t> acquire(uint32_t slot);
    // Presents `image` once its frame signalled renderDone(image). False when the swapchain
    // is out of date or suboptimal: recreate it.
    bool present(uint32_t image);

    VkSemaphore acquired(uint32_t slot) const { return acquired_[slot]; }
    VkSemaphore renderDone(uint32_t image) const { return images_[image].renderDone; }
    VkImage image(uint32_t image) const { return images_[image].image; }
    VkFramebuffer framebuffer(uint32_t image) const { return images_[image].framebuffer; }
    VkRenderPass uiRenderPass() const { return renderPass_; }
    VkFormat format() const { return format_; }
    VkExtent2D extent() const { return extent_; }
    uint64_t recreations() const { return recreations_; }

private:
    struct SwapImage {
        VkImage image = VK_NULL_HANDLE;
        VkImageView view = VK_NULL_HANDLE;
        VkFramebuffer framebuffer = VK_NULL_HANDLE;
        VkSemaphore renderDone = VK_NULL_HANDLE;
    };
    void destroyImages();

    const Context& context_;
    VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
    VkFormat format_ = VK_FORMAT_UNDEFINED;
    VkColorSpaceKHR colorSpace_ = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
    VkPresentModeKHR presentMode_ = VK_PRESENT_MODE_FIFO_KHR;
    VkExtent2D extent_{0, 0};
    VkRenderPass renderPass_ = VK_NULL_HANDLE;
    std::vector<SwapImage> images_;
    std::vector<VkSemaphore> acquired_;
    uint64_t recreations_ = 0;
};

}  // namespace lw::view
