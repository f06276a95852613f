#include "presenter.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "lightwarp/barriers.hpp"
#include "lightwarp/context.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw::view {
namespace {

// The presenter's barriers are all on one-mip colour images.
VkImageMemoryBarrier2 colorBarrier(VkImage image, const ImageAccessState& from, const ImageAccessState& to) {
    return imageBarrier(image, VK_IMAGE_ASPECT_COLOR_BIT, from, to);
}

void barriers(VkCommandBuffer cmd, const std::vector<VkImageMemoryBarrier2>& images, const VkMemoryBarrier2* memory = nullptr) {
    pipelineBarrier(cmd, images.data(), uint32_t(images.size()), memory, memory ? 1 : 0);
}

}  // namespace

Presenter::Presenter(const Context& context, FrameLoop& loop)
    : context_(context), loop_(loop), swapchain_(context, loop.framesInFlight()) {}

bool Presenter::fitFramebuffer(int width, int height) {
    const VkExtent2D current = swapchain_.extent();
    if (!stale_ && uint32_t(width) == current.width && uint32_t(height) == current.height) return false;
    loop_.finish();
    stale_ = false;
    return swapchain_.recreate(uint32_t(std::max(width, 0)), uint32_t(std::max(height, 0)));
}

bool Presenter::canShow(VkFormat format) const {
    if (isDepthFormat(format)) return false;
    VkFormatProperties properties;
    vkGetPhysicalDeviceFormatProperties(context_.physicalDevice(), format, &properties);
    return properties.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_SRC_BIT;
}

std::optional<Presenter::Target> Presenter::acquire() {
    const uint32_t slot = loop_.waitForNextSlot();
    const std::optional<uint32_t> image = swapchain_.acquire(slot);
    if (!image) {
        stale_ = true;
        return std::nullopt;
    }
    return Target{slot, *image};
}

void Presenter::present(RenderGraph& graph, Target target, std::span<const PresentedSlot> slots, VkRect2D imageArea,
                        const std::function<void(VkCommandBuffer)>& recordUi,
                        const std::optional<std::filesystem::path>& screenshot) {
    std::optional<Buffer> capture;
    if (screenshot) {
        const VkExtent2D extent = swapchain_.extent();
        capture.emplace(context_,
                        BufferDesc{VkDeviceSize(extent.width) * extent.height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                   MemoryLocation::HostVisible},
                        "viewer screenshot");
    }
    FramePresentation presentation;
    presentation.recordAfterGraph = [&](VkCommandBuffer cmd) {
        record(cmd, graph, target.image, slots, imageArea, recordUi, capture ? &*capture : nullptr);
    };
    presentation.wait = swapchain_.acquired(target.slot);
    presentation.waitStages = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
    presentation.signal = swapchain_.renderDone(target.image);
    loop_.renderFrame(graph, presentation);
    if (!swapchain_.present(target.image)) stale_ = true;

    if (capture) {
        loop_.finish();
        writeScreenshot(*capture, *screenshot);
    }
}

void Presenter::record(VkCommandBuffer cmd, const RenderGraph& graph, uint32_t imageIndex, std::span<const PresentedSlot> slots,
                       VkRect2D imageArea, const std::function<void(VkCommandBuffer)>& recordUi, const Buffer* capture) const {
    const VkImage target = swapchain_.image(imageIndex);
    const VkExtent2D extent = swapchain_.extent();

    // The graph leaves its outputs readable by copies; a blit is another stage.
    std::vector<VkImageMemoryBarrier2> before;
    for (const PresentedSlot& source : slots) {
        const VkImageLayout layout = graph.finalLayout(source.slot);
        before.push_back(colorBarrier(graph.image(source.slot).handle(), {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, layout},
                                      {VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_READ_BIT, layout}));
    }
    // Chained to the acquire semaphore's wait (all transfers).
    before.push_back(
        colorBarrier(target, {VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED},
                     {VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL}));
    barriers(cmd, before);
    for (const PresentedSlot& source : slots) {
        const Image& image = graph.image(source.slot);
        const int32_t srcFrom = int32_t(std::lround(source.from * image.width()));
        const int32_t srcTo = int32_t(std::lround(source.to * image.width()));
        const int32_t dstFrom = imageArea.offset.x + int32_t(std::lround(source.from * imageArea.extent.width));
        const int32_t dstTo = imageArea.offset.x + int32_t(std::lround(source.to * imageArea.extent.width));
        if (srcTo <= srcFrom || dstTo <= dstFrom) continue;
        VkImageBlit blit{};
        blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.srcOffsets[0] = {srcFrom, 0, 0};
        blit.srcOffsets[1] = {srcTo, int32_t(image.height()), 1};
        blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.dstOffsets[0] = {dstFrom, imageArea.offset.y, 0};
        blit.dstOffsets[1] = {dstTo, imageArea.offset.y + int32_t(imageArea.extent.height), 1};
        vkCmdBlitImage(cmd, image.handle(), graph.finalLayout(source.slot), target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                       &blit, VK_FILTER_NEAREST);
    }
    // The graph's next frame synchronizes with copies of its outputs: chain the blits to them.
    std::vector<VkImageMemoryBarrier2> after;
    for (const PresentedSlot& source : slots) {
        const VkImageLayout layout = graph.finalLayout(source.slot);
        after.push_back(colorBarrier(graph.image(source.slot).handle(), {VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_NONE, layout},
                                     {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, layout}));
    }
    after.push_back(
        colorBarrier(target, {VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL},
                     {VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                      VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                      VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}));
    barriers(cmd, after);

    VkRenderPassBeginInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    pass.renderPass = swapchain_.uiRenderPass();
    pass.framebuffer = swapchain_.framebuffer(imageIndex);
    pass.renderArea.extent = extent;
    vkCmdBeginRenderPass(cmd, &pass, VK_SUBPASS_CONTENTS_INLINE);
    // The docked panel's strip holds no blit: without a clear it would show whatever the
    // swapchain image last held through the panel's translucent background.
    if (imageArea.offset.x > 0) {
        VkClearAttachment clear{VK_IMAGE_ASPECT_COLOR_BIT, 0, {}};
        clear.clearValue.color = {{0.06f, 0.06f, 0.06f, 1.0f}};
        const VkClearRect strip{{{0, 0}, {uint32_t(imageArea.offset.x), extent.height}}, 0, 1};
        vkCmdClearAttachments(cmd, 1, &clear, 1, &strip);
    }
    recordUi(cmd);
    vkCmdEndRenderPass(cmd);

    if (!capture) return;
    // The render pass made its writes visible to transfers (swapchain.cpp).
    barriers(cmd,
             {colorBarrier(target, {VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR},
                           {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL})});
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {extent.width, extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, capture->handle(), 1, &copy);
    VkMemoryBarrier2 toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    toHost.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    toHost.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    toHost.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
    toHost.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
    // Back for presenting; the frame's semaphore signal waits for the transition.
    barriers(cmd,
             {colorBarrier(target, {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL},
                           {VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR})},
             &toHost);
}

void Presenter::writeScreenshot(const Buffer& capture, const std::filesystem::path& file) const {
    const VkExtent2D extent = swapchain_.extent();
    const auto* bytes = static_cast<const uint8_t*>(capture.mapped());
    std::vector<uint8_t> rgba(bytes, bytes + size_t(extent.width) * extent.height * 4);
    if (swapchain_.format() == VK_FORMAT_B8G8R8A8_UNORM)
        for (size_t i = 0; i < rgba.size(); i += 4) std::swap(rgba[i], rgba[i + 2]);
    writeImage(file, extent.width, extent.height, rgba);
}

}  // namespace lw::view
