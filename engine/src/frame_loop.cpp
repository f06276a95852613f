#include "lightwarp/frame_loop.hpp"

#include <chrono>

#include "lightwarp/context.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {

FrameLoop::FrameLoop(const Context& context, uint32_t framesInFlight)
    : context_(context), slots_(framesInFlight), profiler_(context, framesInFlight) {
    for (Slot& slot : slots_) {
        VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        poolInfo.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
        poolInfo.queueFamilyIndex = context.queueFamily();
        check(vkCreateCommandPool(context.device(), &poolInfo, nullptr, &slot.pool), "frame command pool");
        VkCommandBufferAllocateInfo allocateInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        allocateInfo.commandPool = slot.pool;
        allocateInfo.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        allocateInfo.commandBufferCount = 1;
        check(vkAllocateCommandBuffers(context.device(), &allocateInfo, &slot.cmd), "frame command buffer");
        VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        check(vkCreateFence(context.device(), &fenceInfo, nullptr, &slot.fence), "frame fence");
        slot.arena = std::make_unique<DescriptorArena>(context);
    }
}

FrameLoop::~FrameLoop() {
    vkDeviceWaitIdle(context_.device());
    for (Slot& slot : slots_) {
        slot.arena.reset();
        vkDestroyFence(context_.device(), slot.fence, nullptr);
        vkDestroyCommandPool(context_.device(), slot.pool, nullptr);
    }
}

void FrameLoop::waitAndCollect(uint32_t index) {
    Slot& slot = slots_[index];
    if (!slot.inFlight) return;
    check(vkWaitForFences(context_.device(), 1, &slot.fence, VK_TRUE, UINT64_MAX), "waiting for a frame");
    check(vkResetFences(context_.device(), 1, &slot.fence), "vkResetFences");
    slot.inFlight = false;
    profiler_.collect(index, slot.cpuRecordMs);
}

void FrameLoop::renderFrame(RenderGraph& graph) {
    const uint32_t index = static_cast<uint32_t>(frameCounter_ % slots_.size());
    waitAndCollect(index);
    Slot& slot = slots_[index];
    // The previous plan's objects stay alive until the frames in flight that use them
    // complete (the graph's timeline), so compiling needs no wait.
    if (graph.needsCompile()) graph.compile();
    const auto start = std::chrono::steady_clock::now();
    slot.arena->reset();
    check(vkResetCommandPool(context_.device(), slot.pool, 0), "vkResetCommandPool");
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(vkBeginCommandBuffer(slot.cmd, &begin), "vkBeginCommandBuffer");
    const FrameSignal done = graph.record(slot.cmd, *slot.arena, &profiler_, index);
    check(vkEndCommandBuffer(slot.cmd), "vkEndCommandBuffer");
    VkCommandBufferSubmitInfo cmdInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
    cmdInfo.commandBuffer = slot.cmd;
    VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
    submit.commandBufferInfoCount = 1;
    submit.pCommandBufferInfos = &cmdInfo;
    VkSemaphoreSubmitInfo signal{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
    signal.semaphore = done.semaphore;
    signal.value = done.value;
    signal.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    submit.signalSemaphoreInfoCount = 1;
    submit.pSignalSemaphoreInfos = &signal;
    check(vkQueueSubmit2(context_.queue(), 1, &submit, slot.fence), "vkQueueSubmit2");
    slot.inFlight = true;
    lastCpuRecordMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    slot.cpuRecordMs = lastCpuRecordMs_;
    ++frameCounter_;
}

void FrameLoop::finish() {
    // Oldest first, so frames reach the profiler in submission order.
    for (uint64_t i = 0; i < slots_.size(); ++i) waitAndCollect(static_cast<uint32_t>((frameCounter_ + i) % slots_.size()));
}

}  // namespace lw
