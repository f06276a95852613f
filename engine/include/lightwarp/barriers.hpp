#pragma once
// Thin synchronization2 helpers. Passes never call these: the render graph derives its
// barriers from the declared accesses; the staging transfers of resources.cpp use them.
#include <vulkan/vulkan.h>

namespace lw {

struct ImageAccessState {
    VkPipelineStageFlags2 stage = VK_PIPELINE_STAGE_2_NONE;
    VkAccessFlags2 access = VK_ACCESS_2_NONE;
    VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
};

VkImageMemoryBarrier2 imageBarrier(VkImage image, VkImageAspectFlags aspect, const ImageAccessState& from,
                                   const ImageAccessState& to, uint32_t baseMip = 0, uint32_t mipCount = VK_REMAINING_MIP_LEVELS);
void pipelineBarrier(VkCommandBuffer cmd, const VkImageMemoryBarrier2* imageBarriers, uint32_t imageBarrierCount,
                     const VkMemoryBarrier2* memoryBarriers = nullptr, uint32_t memoryBarrierCount = 0);

}  // namespace lw
