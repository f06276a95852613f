#include "lightwarp/barriers.hpp"

namespace lw {

VkImageMemoryBarrier2 imageBarrier(VkImage image, VkImageAspectFlags aspect, const ImageAccessState& from,
                                   const ImageAccessState& to, uint32_t baseMip, uint32_t mipCount) {
    VkImageMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    barrier.srcStageMask = from.stage;
    barrier.srcAccessMask = from.access;
    barrier.dstStageMask = to.stage;
    barrier.dstAccessMask = to.access;
    barrier.oldLayout = from.layout;
    barrier.newLayout = to.layout;
    barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = image;
    barrier.subresourceRange = {aspect, baseMip, mipCount, 0, 1};
    return barrier;
}

void pipelineBarrier(VkCommandBuffer cmd, const VkImageMemoryBarrier2* imageBarriers, uint32_t imageBarrierCount,
                     const VkMemoryBarrier2* memoryBarriers, uint32_t memoryBarrierCount) {
    if (imageBarrierCount == 0 && memoryBarrierCount == 0) return;
    VkDependencyInfo dependency{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dependency.imageMemoryBarrierCount = imageBarrierCount;
    dependency.pImageMemoryBarriers = imageBarriers;
    dependency.memoryBarrierCount = memoryBarrierCount;
    dependency.pMemoryBarriers = memoryBarriers;
    vkCmdPipelineBarrier2(cmd, &dependency);
}

}  // namespace lw
