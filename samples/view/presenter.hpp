#pragma once
// The window's side of a frame: the graph's images blitted into the image area of the next
// swapchain image (side by side for the split view), the rest (the docked panel's strip)
// cleared, the UI recorded over them in the swapchain's render pass, the image presented; and for a screenshot the presented image read back in the
// same frame.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>

#include "lightwarp/frame_loop.hpp"
#include "lightwarp/resources.hpp"
#include "swapchain.hpp"

namespace lw {
class RenderGraph;
}

namespace lw::view {

// An image slot of the graph shown across part of the image area's width.
struct PresentedSlot {
    std::string slot;
    float from, to;  // fractions of the image area's width
};

class Presenter {
public:
    Presenter(const Context& context, FrameLoop& loop);

    // Recreates the swapchain, after the frames in flight, when the framebuffer is no longer
    // width x height or the last frame found the swapchain out of date. True when it did and
    // the swapchain has images: extent() may have changed.
    bool fitFramebuffer(int width, int height);
    bool usable() const { return swapchain_.usable(); }
    VkExtent2D extent() const { return swapchain_.extent(); }
    VkRenderPass uiRenderPass() const { return swapchain_.uiRenderPass(); }
    // Images of `format` can be shown: colour formats the device blits from.
    bool canShow(VkFormat format) const;

    // The swapchain image a frame draws into, and the frame slot whose semaphore acquired it.
    struct Target {
        uint32_t slot, image;
    };
    // Waits for the next frame slot and acquires its image; nullopt when the swapchain is out
    // of date (the next fitFramebuffer recreates it).
    std::optional<Target> acquire();
    // Renders a frame of `graph` with `slots` blitted into `imageArea` of the target (the
    // graph's images are its size; the columns left of it are cleared) and `recordUi` recorded
    // in the UI render pass over them, and presents it. With `screenshot`, waits for the frame
    // and writes the presented image to that file.
    void present(RenderGraph& graph, Target target, std::span<const PresentedSlot> slots, VkRect2D imageArea,
                 const std::function<void(VkCommandBuffer)>& recordUi, const std::optional<std::filesystem::path>& screenshot);

private:
    void record(VkCommandBuffer cmd, const RenderGraph& graph, uint32_t imageIndex, std::span<const PresentedSlot> slots,
                VkRect2D imageArea, const std::function<void(VkCommandBuffer)>& recordUi, const Buffer* capture) const;
    void writeScreenshot(const Buffer& capture, const std::filesystem::path& file) const;

    const Context& context_;
    FrameLoop& loop_;
    Swapchain swapchain_;
    bool stale_ = true;  // recreate the swapchain before the next frame
};

}  // namespace lw::view
