#include "lightwarp/gpu_profiler.hpp"

#include "lightwarp/context.hpp"
#include "lightwarp/error.hpp"

namespace lw {

GpuProfiler::GpuProfiler(const Context& context, uint32_t framesInFlight, uint32_t maxPasses)
    : context_(context), enabled_(context.timestampsSupported()), maxPasses_(maxPasses), slots_(framesInFlight) {
    capture_.device = {context.properties().deviceName, context.driverName(), versionString(context.properties().apiVersion),
                       context.timestampPeriodNs()};
    capture_.width = capture_.height = 0;
    capture_.cpuCompileMs = 0;
    if (!enabled_) return;
    for (Slot& slot : slots_) {
        VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        info.queryType = VK_QUERY_TYPE_TIMESTAMP;
        info.queryCount = 2 * maxPasses_;
        check(vkCreateQueryPool(context.device(), &info, nullptr, &slot.pool), "creating timestamp query pool");
        vkResetQueryPool(context.device(), slot.pool, 0, info.queryCount);
    }
}

GpuProfiler::~GpuProfiler() {
    for (Slot& slot : slots_)
        if (slot.pool) vkDestroyQueryPool(context_.device(), slot.pool, nullptr);
}

void GpuProfiler::beginFrame(VkCommandBuffer, uint32_t slot, std::vector<std::string> passNames) {
    if (!enabled_) return;
    Slot& target = slots_.at(slot);
    if (passNames.size() > maxPasses_)
        throw Error("profiler: " + std::to_string(passNames.size()) + " passes, at most " + std::to_string(maxPasses_));
    if (target.pending) throw Error("profiler: slot " + std::to_string(slot) + " recorded again before collect()");
    target.passNames = std::move(passNames);
    target.pending = true;
}

void GpuProfiler::beginPass(VkCommandBuffer cmd, uint32_t slot, uint32_t pass) {
    if (enabled_) vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, slots_.at(slot).pool, 2 * pass);
}

void GpuProfiler::endPass(VkCommandBuffer cmd, uint32_t slot, uint32_t pass) {
    if (enabled_) vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, slots_.at(slot).pool, 2 * pass + 1);
}

void GpuProfiler::collect(uint32_t slot, double cpuRecordMs) {
    if (!enabled_) return;
    Slot& source = slots_.at(slot);
    if (!source.pending) return;
    source.pending = false;
    const uint32_t queries = 2 * static_cast<uint32_t>(source.passNames.size());
    if (queries == 0) return;
    std::vector<uint64_t> ticks(queries);
    check(vkGetQueryPoolResults(context_.device(), source.pool, 0, queries, ticks.size() * sizeof(uint64_t), ticks.data(),
                                sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
          "reading timestamps");
    vkResetQueryPool(context_.device(), source.pool, 0, queries);

    const uint32_t bits = context_.timestampValidBits();
    const uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
    const double msPerTick = context_.timestampPeriodNs() * 1e-6;
    // Differences modulo 2^bits stay right across one wrap of the counter.
    auto elapsedMs = [&](uint64_t from, uint64_t to) { return double((to - from) & mask) * msPerTick; };

    if (capture_.passNames != source.passNames) {
        capture_.passNames = source.passNames;
        capture_.frames.clear();
    }
    const uint64_t frameStart = ticks.front() & mask;
    if (!haveFirst_) {
        firstTimestamp_ = frameStart;
        haveFirst_ = true;
    }
    FrameTiming frame;
    frame.cpuRecordMs = cpuRecordMs;
    frame.gpuStartMs = elapsedMs(firstTimestamp_, frameStart);
    for (uint32_t pass = 0; pass < source.passNames.size(); ++pass) {
        frame.passGpuMs.push_back(elapsedMs(ticks[2 * pass] & mask, ticks[2 * pass + 1] & mask));
        frame.passGpuStartMs.push_back(elapsedMs(frameStart, ticks[2 * pass] & mask));
    }
    frame.frameGpuMs = elapsedMs(frameStart, ticks.back() & mask);
    capture_.frames.push_back(std::move(frame));
}

void GpuProfiler::clearFrames() {
    capture_.frames.clear();
    haveFirst_ = false;
}

}  // namespace lw
