#pragma once
// The GBuffer node: rasterizes FrameInputs::scene from FrameInputs::camera into the
// per-pixel surface attributes the shape analysis reads (docs/gbuffer.md).
#include <memory>

#include <vulkan/vulkan.h>

#include "lightwarp/node.hpp"
#include "lightwarp/pipeline.hpp"

namespace lw {

class GBufferNode : public Node {
public:
    static constexpr VkFormat kNormalFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
    static constexpr VkFormat kDepthFormat = VK_FORMAT_R32_SFLOAT;
    // sRGB-encoded 8 bits, decoded to linear when read: the albedo is a [0, 1] reflectance made
    // of 8-bit sRGB textures and colours, and half floats held it in twice the memory.
    static constexpr VkFormat kAlbedoFormat = VK_FORMAT_R8G8B8A8_SRGB;
    static constexpr VkFormat kZBufferFormat = VK_FORMAT_D32_SFLOAT;

    static const NodeTypeInfo& typeInfo();
    void setup(NodeSetup& setup) override;
    std::optional<TileFootprint> tileFootprint(uint32_t width, uint32_t height) const override;

private:
    std::unique_ptr<GraphicsPipeline> pipeline_;  // made once, like every node's pipelines
};

}  // namespace lw
