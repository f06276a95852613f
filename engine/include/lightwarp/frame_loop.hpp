#pragma once
// Frames in flight: each slot has its command buffer, fence, descriptor arena and query
// pool. Rendering a frame waits only for the frame that last used the same slot, then
// reads that frame's timestamps, so the CPU records frame N+1 while the GPU runs frame N.
//
// Errors: a frame is one submission, so a failure of its submission or of waiting for it
// (VK_ERROR_DEVICE_LOST, VK_ERROR_OUT_OF_DEVICE_MEMORY...) cannot be pinned on one pass; the
// lw::Error names the frame and every pass it held. A failure while a pass records names
// that pass (RenderGraph::record). After such an error the loop is not used again:
// destroying it waits for the device and frees its slots.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "lightwarp/gpu_profiler.hpp"
#include "lightwarp/pipeline.hpp"

namespace lw {

class Context;
class RenderGraph;

// What a presenting application adds to a frame: commands recorded after the graph's (a
// copy into the swapchain image, a UI), a semaphore the submission waits for before them
// (image acquired) and one it signals when done (ready to present).
struct FramePresentation {
    std::function<void(VkCommandBuffer)> recordAfterGraph;
    VkSemaphore wait = VK_NULL_HANDLE;
    VkPipelineStageFlags2 waitStages = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    VkSemaphore signal = VK_NULL_HANDLE;
};

class FrameLoop {
public:
    FrameLoop(const Context& context, uint32_t framesInFlight = 2);
    ~FrameLoop();
    FrameLoop(const FrameLoop&) = delete;
    FrameLoop& operator=(const FrameLoop&) = delete;

    // Records and submits one frame of `graph` (compiling it first when needed).
    void renderFrame(RenderGraph& graph, const FramePresentation& presentation = {});
    // Waits for the frame that last used the slot the next renderFrame records into and
    // returns that slot: its semaphores may then be reused.
    uint32_t waitForNextSlot();
    // Waits for every frame in flight and collects its timings.
    void finish();

    uint32_t framesInFlight() const { return static_cast<uint32_t>(slots_.size()); }
    uint64_t framesSubmitted() const { return frameCounter_; }
    GpuProfiler& profiler() { return profiler_; }
    // CPU time of the last renderFrame spent recording and submitting.
    double lastCpuRecordMs() const { return lastCpuRecordMs_; }

private:
    struct Slot {
        VkCommandPool pool = VK_NULL_HANDLE;
        VkCommandBuffer cmd = VK_NULL_HANDLE;
        VkFence fence = VK_NULL_HANDLE;
        std::unique_ptr<DescriptorArena> arena;
        bool inFlight = false;
        double cpuRecordMs = 0;
        uint64_t frame = 0;                  // the frame last submitted from this slot
        std::vector<std::string> passNames;  // and its passes, for error messages
    };
    void waitAndCollect(uint32_t slot);
    [[noreturn]] void rethrowForFrame(const Slot& slot) const;
    const Context& context_;
    std::vector<Slot> slots_;
    GpuProfiler profiler_;
    uint64_t frameCounter_ = 0;
    double lastCpuRecordMs_ = 0;
};

}  // namespace lw
