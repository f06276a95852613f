#pragma once
// A Scene on the GPU: every mesh in one vertex buffer and one index buffer, one draw per
// mesh, the materials in a storage buffer and the base-color textures as sampled sRGB
// images. Uploaded once (blocking); read-only afterwards, so passes that draw it need no
// barriers for it.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "lightwarp/host_layout.hpp"
#include "lightwarp/resources.hpp"
#include "lightwarp/scene.hpp"

namespace lw {

class Context;

// One element of materialBuffer(), std430; twin of GpuMaterial in shaders/gbuffer.frag.
struct GpuMaterial {
    glm::vec4 baseColorFactor{1.0f};
    float roughness = 0.5f;
    float metallic = 0.0f;
    float padding[2]{};
};
// gbuffer.frag's Materials block is a runtime array of these, checked at pipeline creation.
inline const HostLayout& gpuMaterialLayout() {
    static const HostLayout layout = LW_HOST_LAYOUT(GpuMaterial, baseColorFactor, roughness, metallic, padding);
    return layout;
}

// vkCmdDrawIndexed arguments of one mesh.
struct GpuDraw {
    uint32_t firstIndex = 0;
    uint32_t indexCount = 0;
    int32_t vertexOffset = 0;
    uint32_t material = 0;
    bool doubleSided = false;  // the material's
};

class GpuScene {
public:
    // Throws lw::Error for a scene without triangles or with an out-of-range material or
    // texture index.
    GpuScene(const Context& context, const Scene& scene);

    // lw::Vertex records, tightly packed (position, normal, uv, color).
    const Buffer& vertexBuffer() const { return vertices_; }
    // uint32 indices relative to each draw's vertexOffset.
    const Buffer& indexBuffer() const { return indices_; }
    // GpuMaterial per scene material, in the scene's order.
    const Buffer& materialBuffer() const { return materials_; }
    // Sorted by base-color texture and sampler, so a pass rebinds them only when they change.
    const std::vector<GpuDraw>& draws() const { return draws_; }
    const Bounds& bounds() const { return bounds_; }
    // Unique among the scenes of this process, never reused: what a cached pass compares.
    uint64_t id() const { return id_; }
    uint32_t materialCount() const { return uint32_t(textureOfMaterial_.size()); }

    // Base-color texture of a material in SHADER_READ_ONLY_OPTIMAL: its own, or a 1x1
    // white one for a material without, so shaders always multiply factor by texture.
    const Image& baseColorTexture(uint32_t material) const { return textures_[textureOfMaterial_.at(material)]; }
    // Linear filtering with the material's wrap modes (Material::wrapU, wrapV).
    VkSampler sampler(uint32_t material) const { return samplers_[samplerOfMaterial_.at(material)].handle(); }

private:
    uint64_t id_;
    Buffer vertices_, indices_, materials_;
    std::vector<GpuDraw> draws_;
    Bounds bounds_;
    std::vector<Image> textures_;              // the scene's, then the white fallback
    std::vector<uint32_t> textureOfMaterial_;  // per material, into textures_
    std::vector<Sampler> samplers_;            // one per wrap-mode pair in use
    std::vector<uint32_t> samplerOfMaterial_;  // per material, into samplers_
};

}  // namespace lw
