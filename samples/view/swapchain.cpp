#include "swapchain.hpp"

#include <algorithm>

#include "lightwarp/context.hpp"
#include "lightwarp/error.hpp"

namespace lw::view {
namespace {

VkSemaphore makeSemaphore(VkDevice device) {
    VkSemaphoreCreateInfo info{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore semaphore = VK_NULL_HANDLE;
    check(vkCreateSemaphore(device, &info, nullptr, &semaphore), "vkCreateSemaphore");
    return semaphore;
}

}  // namespace

Swapchain::Swapchain(const Context& context, uint32_t framesInFlight) : context_(context) {
    if (!context.surface()) throw Error("the viewer's context has no window surface");
    uint32_t count = 0;
    VkPhysicalDevice physical = context.physicalDevice();
    check(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, context.surface(), &count, nullptr), "surface formats");
    std::vector<VkSurfaceFormatKHR> formats(count);
    check(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, context.surface(), &count, formats.data()), "surface formats");
    // UNORM: the graph's output already holds sRGB-encoded bytes, copied as they are.
    const auto unorm = std::find_if(formats.begin(), formats.end(), [](const VkSurfaceFormatKHR& f) {
        return (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) &&
               f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
    });
    if (unorm == formats.end()) throw Error("the window surface offers no B8G8R8A8_UNORM or R8G8B8A8_UNORM format");
    format_ = unorm->format;
    colorSpace_ = unorm->colorSpace;

    check(vkGetPhysicalDeviceSurfacePresentModesKHR(physical, context.surface(), &count, nullptr), "present modes");
    std::vector<VkPresentModeKHR> modes(count);
    check(vkGetPhysicalDeviceSurfacePresentModesKHR(physical, context.surface(), &count, modes.data()), "present modes");
    // Mailbox shows the newest frame without tearing and never blocks the loop; FIFO always exists.
    if (std::find(modes.begin(), modes.end(), VK_PRESENT_MODE_MAILBOX_KHR) != modes.end())
        presentMode_ = VK_PRESENT_MODE_MAILBOX_KHR;

    // The UI draws over the graph's image, already copied in, and leaves it for presenting.
    VkAttachmentDescription attachment{};
    attachment.format = format_;
    attachment.samples = VK_SAMPLE_COUNT_1_BIT;
    attachment.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    attachment.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    attachment.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    attachment.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    attachment.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkAttachmentReference reference{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &reference;
    // In: after the copy of the graph's image (a barrier to COLOR_ATTACHMENT_OUTPUT). Out: visible
    // to a transfer that reads the image back for a screenshot.
    VkSubpassDependency dependencies[2]{};
    dependencies[0].srcSubpass = VK_SUBPASS_EXTERNAL;
    dependencies[0].dstSubpass = 0;
    dependencies[0].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dependencies[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dependencies[0].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    dependencies[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    dependencies[1].srcSubpass = 0;
    dependencies[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    dependencies[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dependencies[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
    dependencies[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    dependencies[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    VkRenderPassCreateInfo passInfo{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    passInfo.attachmentCount = 1;
    passInfo.pAttachments = &attachment;
    passInfo.subpassCount = 1;
    passInfo.pSubpasses = &subpass;
    passInfo.dependencyCount = 2;
    passInfo.pDependencies = dependencies;
    check(vkCreateRenderPass(context.device(), &passInfo, nullptr, &renderPass_), "vkCreateRenderPass");
    for (uint32_t i = 0; i < framesInFlight; ++i) acquired_.push_back(makeSemaphore(context.device()));
}

Swapchain::~Swapchain() {
    vkDeviceWaitIdle(context_.device());
    destroyImages();
    if (swapchain_) vkDestroySwapchainKHR(context_.device(), swapchain_, nullptr);
    for (VkSemaphore semaphore : acquired_) vkDestroySemaphore(context_.device(), semaphore, nullptr);
    vkDestroyRenderPass(context_.device(), renderPass_, nullptr);
}

void Swapchain::destroyImages() {
    for (SwapImage& image : images_) {
        vkDestroyFramebuffer(context_.device(), image.framebuffer, nullptr);
        vkDestroyImageView(context_.device(), image.view, nullptr);
        vkDestroySemaphore(context_.device(), image.renderDone, nullptr);
    }
    images_.clear();
}

bool Swapchain::recreate(uint32_t width, uint32_t height) {
    VkDevice device = context_.device();
    // Presents have no fence: idle is the only point where old images and semaphores are free.
    check(vkDeviceWaitIdle(device), "vkDeviceWaitIdle");
    destroyImages();
    VkSurfaceCapabilitiesKHR capabilities;
    check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(context_.physicalDevice(), context_.surface(), &capabilities),
          "surface capabilities");
    VkExtent2D extent = capabilities.currentExtent;
    if (extent.width == UINT32_MAX) {
        extent.width = std::clamp(width, capabilities.minImageExtent.width, capabilities.maxImageExtent.width);
        extent.height = std::clamp(height, capabilities.minImageExtent.height, capabilities.maxImageExtent.height);
    }
    if (width == 0 || height == 0 || extent.width == 0 || extent.height == 0) {
        if (swapchain_) vkDestroySwapchainKHR(device, swapchain_, nullptr);
        swapchain_ = VK_NULL_HANDLE;
        extent_ = {0, 0};
        return false;
    }
    const VkImageUsageFlags wanted =
        VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    if ((capabilities.supportedUsageFlags & wanted) != wanted)
        throw Error("the window surface does not allow transfers to and from its images");
    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = context_.surface();
    info.minImageCount = capabilities.minImageCount + 1;
    if (capabilities.maxImageCount > 0) info.minImageCount = std::min(info.minImageCount, capabilities.maxImageCount);
    info.imageFormat = format_;
    info.imageColorSpace = colorSpace_;
    info.imageExtent = extent;
    info.imageArrayLayers = 1;
    info.imageUsage = wanted;
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = capabilities.currentTransform;
    info.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    if (!(capabilities.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR))
        info.compositeAlpha = VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR;
    info.presentMode = presentMode_;
    info.clipped = VK_TRUE;
    info.oldSwapchain = swapchain_;
    VkSwapchainKHR created = VK_NULL_HANDLE;
    check(vkCreateSwapchainKHR(device, &info, nullptr, &created), "vkCreateSwapchainKHR");
    if (swapchain_) vkDestroySwapchainKHR(device, swapchain_, nullptr);
    swapchain_ = created;
    extent_ = extent;
    ++recreations_;

    uint32_t count = 0;
    check(vkGetSwapchainImagesKHR(device, swapchain_, &count, nullptr), "vkGetSwapchainImagesKHR");
    std::vector<VkImage> handles(count);
    check(vkGetSwapchainImagesKHR(device, swapchain_, &count, handles.data()), "vkGetSwapchainImagesKHR");
    for (VkImage handle : handles) {
        SwapImage& image = images_.emplace_back();
        image.image = handle;
        VkImageViewCreateInfo viewInfo{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        viewInfo.image = handle;
        viewInfo.viewType = VK_IMAGE_VIEW_TYPE_2D;
        viewInfo.format = format_;
        viewInfo.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        check(vkCreateImageView(device, &viewInfo, nullptr, &image.view), "swapchain image view");
        VkFramebufferCreateInfo framebufferInfo{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        framebufferInfo.renderPass = renderPass_;
        framebufferInfo.attachmentCount = 1;
        framebufferInfo.pAttachments = &image.view;
        framebufferInfo.width = extent.width;
        framebufferInfo.height = extent.height;
        framebufferInfo.layers = 1;
        check(vkCreateFramebuffer(device, &framebufferInfo, nullptr, &image.framebuffer), "swapchain framebuffer");
        // One per image: a present may still wait on it until that image is acquired again.
        image.renderDone = makeSemaphore(device);
    }
    return true;
}

std::optional<uint32_t> Swapchain::acquire(uint32_t slot) {
    uint32_t index = 0;
    const VkResult result =
        vkAcquireNextImageKHR(context_.device(), swapchain_, UINT64_MAX, acquired_[slot], VK_NULL_HANDLE, &index);
    if (result == VK_ERROR_OUT_OF_DATE_KHR) return std::nullopt;
    if (result != VK_SUBOPTIMAL_KHR) check(result, "vkAcquireNextImageKHR");
    return index;
}

bool Swapchain::present(uint32_t image) {
    VkPresentInfoKHR info{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    info.waitSemaphoreCount = 1;
    info.pWaitSemaphores = &images_[image].renderDone;
    info.swapchainCount = 1;
    info.pSwapchains = &swapchain_;
    info.pImageIndices = &image;
    const VkResult result = vkQueuePresentKHR(context_.queue(), &info);
    if (result == VK_ERROR_OUT_OF_DATE_KHR || result == VK_SUBOPTIMAL_KHR) return false;
    check(result, "vkQueuePresentKHR");
    return true;
}

}  // namespace lw::view
