#pragma once
// The host's own G-buffer: its geometry in its own vertex format, its own raster pipeline
// and its own attachments, written in lightwarp's G-buffer conventions (docs/gbuffer.md).
#include <memory>
#include <vector>

#include <vulkan/vulkan.h>
#include <glm/glm.hpp>

#include "host_device.hpp"

namespace lw {
struct Scene;
class ShaderCompiler;
}  // namespace lw

namespace host {

// The attachments lightwarp imports (normal, depth, albedo) and the z-buffer it does not see.
struct GBufferTargets {
    GBufferTargets(const Device& device, uint32_t width, uint32_t height);
    Image normal, depth, albedo, zbuffer;
};

class GBufferRenderer {
public:
    // Compiles shaders/host_gbuffer.* with `compiler` (the host could load SPIR-V instead).
    GBufferRenderer(const Device& device, lw::ShaderCompiler& compiler, const lw::Scene& scene);
    ~GBufferRenderer();
    GBufferRenderer(const GBufferRenderer&) = delete;
    GBufferRenderer& operator=(const GBufferRenderer&) = delete;

    // Leaves normal, depth and albedo in COLOR_ATTACHMENT_OPTIMAL, written by the
    // color-attachment-output stage: the state the graph imports them in.
    void record(VkCommandBuffer cmd, const GBufferTargets& targets, const glm::mat4& view, const glm::mat4& projection) const;

private:
    struct Draw {
        uint32_t firstIndex, indexCount;
        int32_t vertexOffset;
        bool doubleSided;
    };
    VkDevice device_;
    std::unique_ptr<Buffer> vertices_, indices_;
    std::vector<Draw> draws_;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace host
