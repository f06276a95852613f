#include "lightwarp/frame_loop.hpp"

#include <array>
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

void FrameLoop::rethrowForFrame(const Slot& slot) const {
    std::string passes;
    for (const std::string& name : slot.passNames) passes += (passes.empty() ? "" : ", ") + name;
    try {
        throw;
    } catch (const Error& error) {
        throw Error("frame " + std::to_string(slot.frame) + " (one submission: " + passes + "): " + error.what());
    }
}

void FrameLoop::waitAndCollect(uint32_t index) {
    Slot& slot = slots_[index];
    if (!slot.inFlight) return;
    try {
        check(vkWaitForFences(context_.device(), 1, &slot.fence, VK_TRUE, UINT64_MAX), "waiting for the frame");
        check(vkResetFences(context_.device(), 1, &slot.fence), "vkResetFences");
        slot.inFlight = false;
        profiler_.collect(index, slot.cpuRecordMs);
    } catch (const Error&) {
        rethrowForFrame(slot);
    }
}

uint32_t FrameLoop::waitForNextSlot() {
    const uint32_t index = static_cast<uint32_t>(frameCounter_ % slots_.size());
    waitAndCollect(index);
    return index;
}

void FrameLoop::renderFrame(RenderGraph& graph, const FramePresentation& presentation) {
    const uint32_t index = waitForNextSlot();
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
    if (presentation.recordAfterGraph) presentation.recordAfterGraph(slot.cmd);
    check(vkEndCommandBuffer(slot.cmd), "vkEndCommandBuffer");
    VkCommandBufferSubmitInfo cmdInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
    cmdInfo.commandBuffer = slot.cmd;
    VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
    submit.commandBufferInfoCount = 1;
    submit.pCommandBufferInfos = &cmdInfo;
    VkSemaphoreSubmitInfo wait{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
    wait.semaphore = presentation.wait;
    wait.stageMask = presentation.waitStages;
    // The graph's timeline value (its deferred destruction waits for it), and the
    // presentation's binary semaphore when there is one.
    std::array<VkSemaphoreSubmitInfo, 2> signals{};
    signals[0] = {VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
    signals[0].semaphore = done.semaphore;
    signals[0].value = done.value;
    signals[0].stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    signals[1] = {VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
    signals[1].semaphore = presentation.signal;
    signals[1].stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    if (presentation.wait) {
        submit.waitSemaphoreInfoCount = 1;
        submit.pWaitSemaphoreInfos = &wait;
    }
    submit.signalSemaphoreInfoCount = presentation.signal ? 2 : 1;
    submit.pSignalSemaphoreInfos = signals.data();
    slot.frame = frameCounter_;
    slot.passNames.clear();
    for (const CompiledPass& pass : graph.orderedPasses()) slot.passNames.push_back(pass.name);
    try {
        check(vkQueueSubmit2(context_.queue(), 1, &submit, slot.fence), "vkQueueSubmit2");
    } catch (const Error&) {
        rethrowForFrame(slot);
    }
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
