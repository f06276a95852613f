#include "lightwarp/gpu_scene.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include <meshoptimizer.h>

#include "lightwarp/context.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/state_hash.hpp"

namespace lw {

static_assert(sizeof(Vertex) == 36, "the vertex buffer holds lw::Vertex records as they are");

namespace {

Buffer deviceBuffer(const Context& context, std::span<const std::byte> bytes, VkBufferUsageFlags usage, const std::string& name) {
    // Readable back (readBuffer) for tools and tests that check what was uploaded.
    Buffer buffer(
        context,
        {bytes.size(), usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryLocation::Device},
        name);
    uploadBuffer(context, buffer, bytes);
    return buffer;
}

Image srgbTexture(const Context& context, const TextureRGBA8& texture, const std::string& name) {
    if (texture.width == 0 || texture.height == 0 || texture.texels.size() != size_t(texture.width) * texture.height * 4)
        throw Error(name + ": " + std::to_string(texture.width) + "x" + std::to_string(texture.height) + " with " +
                    std::to_string(texture.texels.size()) + " bytes of texels");
    Image image(
        context,
        {texture.width, texture.height, VK_FORMAT_R8G8B8A8_SRGB, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, 1},
        name);
    uploadImage(context, image, std::as_bytes(std::span(texture.texels)), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    return image;
}

VkSamplerAddressMode addressMode(TextureWrap wrap) {
    switch (wrap) {
        case TextureWrap::ClampToEdge: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
        case TextureWrap::MirroredRepeat: return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
        case TextureWrap::Repeat: break;
    }
    return VK_SAMPLER_ADDRESS_MODE_REPEAT;
}

// Appends `mesh` with its triangles in vertex-cache order and its vertices in the order the
// triangles first use them (meshoptimizer): the rasterizer then reuses transformed vertices
// and fetches them in sequence, whatever order the file had (docs/scene.md, "Upload"). The
// triangles, their winding and the vertices they use are those of the mesh.
void appendOptimized(const Mesh& mesh, std::vector<Vertex>& vertices, std::vector<uint32_t>& indices) {
    const size_t firstIndex = indices.size(), firstVertex = vertices.size();
    indices.resize(firstIndex + mesh.indices.size());
    uint32_t* ordered = indices.data() + firstIndex;
    meshopt_optimizeVertexCache(ordered, mesh.indices.data(), mesh.indices.size(), mesh.vertices.size());
    vertices.resize(firstVertex + mesh.vertices.size());
    const size_t used = meshopt_optimizeVertexFetch(vertices.data() + firstVertex, ordered, mesh.indices.size(),
                                                    mesh.vertices.data(), mesh.vertices.size(), sizeof(Vertex));
    vertices.resize(firstVertex + used);  // vertices no triangle uses are dropped
}

}  // namespace

GpuScene::GpuScene(const Context& context, const Scene& scene) : id_(uniqueObjectId()), bounds_(scene.bounds) {
    std::vector<Vertex> vertices;
    std::vector<uint32_t> indices;
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        if (mesh.material >= scene.materials.size())
            throw Error("scene mesh " + std::to_string(m) + ": material " + std::to_string(mesh.material) + " of " +
                        std::to_string(scene.materials.size()));
        if (mesh.indices.empty()) continue;
        draws_.push_back({uint32_t(indices.size()), uint32_t(mesh.indices.size()), int32_t(vertices.size()), mesh.material,
                          scene.materials[mesh.material].doubleSided});
        appendOptimized(mesh, vertices, indices);
    }
    if (draws_.empty()) throw Error("scene: no triangles to upload");
    vertices_ = deviceBuffer(context, asBytes(vertices), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, "scene vertices");
    indices_ = deviceBuffer(context, asBytes(indices), VK_BUFFER_USAGE_INDEX_BUFFER_BIT, "scene indices");

    for (size_t t = 0; t < scene.textures.size(); ++t)
        textures_.push_back(srgbTexture(context, scene.textures[t], "scene texture " + std::to_string(t)));
    const uint32_t white = uint32_t(textures_.size());
    textures_.push_back(srgbTexture(context, {1, 1, {255, 255, 255, 255}}, "scene texture (white)"));

    std::vector<GpuMaterial> materials;
    std::vector<std::pair<TextureWrap, TextureWrap>> samplerWraps;  // of samplers_
    for (size_t m = 0; m < scene.materials.size(); ++m) {
        const Material& material = scene.materials[m];
        if (material.baseColorTexture >= int(scene.textures.size()))
            throw Error("scene material " + std::to_string(m) + ": base-color texture " +
                        std::to_string(material.baseColorTexture) + " of " + std::to_string(scene.textures.size()));
        materials.push_back({material.baseColorFactor, material.roughness, material.metallic, {}});
        textureOfMaterial_.push_back(material.baseColorTexture < 0 ? white : uint32_t(material.baseColorTexture));
        const std::pair wraps{material.wrapU, material.wrapV};
        const auto known = std::find(samplerWraps.begin(), samplerWraps.end(), wraps);
        samplerOfMaterial_.push_back(uint32_t(known - samplerWraps.begin()));
        if (known == samplerWraps.end()) {
            samplerWraps.push_back(wraps);
            samplers_.emplace_back(context, true, addressMode(wraps.first), addressMode(wraps.second),
                                   "scene base color sampler " + std::to_string(samplers_.size()));
        }
    }
    materials_ = deviceBuffer(context, asBytes(materials), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "scene materials");

    std::stable_sort(draws_.begin(), draws_.end(), [&](const GpuDraw& a, const GpuDraw& b) {
        return std::pair(textureOfMaterial_[a.material], samplerOfMaterial_[a.material]) <
               std::pair(textureOfMaterial_[b.material], samplerOfMaterial_[b.material]);
    });
}

}  // namespace lw
