#pragma once
// Per-pass GPU time from timestamp queries. One query pool per frame in flight: a frame's
// results are read when its slot comes round again, after the fence the frame loop
// already waits on, so reading never stalls the GPU or the next frame.
#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "lightwarp/profile_report.hpp"

namespace lw {

class Context;

class GpuProfiler {
public:
    GpuProfiler(const Context& context, uint32_t framesInFlight, uint32_t maxPasses = 256);
    ~GpuProfiler();
    GpuProfiler(const GpuProfiler&) = delete;
    GpuProfiler& operator=(const GpuProfiler&) = delete;

    bool enabled() const { return enabled_; }
    void beginFrame(VkCommandBuffer cmd, uint32_t slot, std::vector<std::string> passNames);
    void beginPass(VkCommandBuffer cmd, uint32_t slot, uint32_t pass);
    void endPass(VkCommandBuffer cmd, uint32_t slot, uint32_t pass);
    // The frame recorded in `slot` has completed: read its timestamps into the capture.
    void collect(uint32_t slot, double cpuRecordMs = 0);

    // Everything measured since construction or the last clear(); frames with a
    // different pass list than the latest are dropped (the graph was recompiled).
    const ProfileCapture& capture() const { return capture_; }
    ProfileCapture& capture() { return capture_; }
    void clearFrames();

private:
    struct Slot {
        VkQueryPool pool = VK_NULL_HANDLE;
        std::vector<std::string> passNames;
        bool pending = false;
    };
    const Context& context_;
    bool enabled_;
    uint32_t maxPasses_;
    std::vector<Slot> slots_;
    ProfileCapture capture_;
    uint64_t firstTimestamp_ = 0;
    bool haveFirst_ = false;
};

}  // namespace lw
