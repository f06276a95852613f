// The materials of a parsed model and the base-color textures they sample.
#include <algorithm>
#include <cmath>

#include <glm/gtc/type_ptr.hpp>

#include "scene_gltf.hpp"

namespace lw::gltf {

namespace {

TextureWrap wrapMode(const ModelContext& context, int gltfWrap, const std::string& where) {
    switch (gltfWrap) {
        case TINYGLTF_TEXTURE_WRAP_REPEAT: return TextureWrap::Repeat;
        case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return TextureWrap::ClampToEdge;
        case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return TextureWrap::MirroredRepeat;
        default: throw context.fail(where + " is " + std::to_string(gltfWrap) + ", not a glTF wrap mode");
    }
}

// Decodes each image once, however many materials sample it.
class MaterialConverter {
public:
    MaterialConverter(const ModelContext& context, std::vector<TextureRGBA8>& textures)
        : context_(context), textures_(textures), textureOfImage_(context.model.images.size(), -1) {}

    Material convert(size_t index) {
        const tinygltf::PbrMetallicRoughness& pbr = context_.model.materials[index].pbrMetallicRoughness;
        const std::string where = "material " + std::to_string(index);
        if (pbr.baseColorFactor.size() != 4) throw context_.fail(where + " has a baseColorFactor without 4 numbers");
        Material material;
        material.baseColorFactor = glm::vec4(glm::make_vec4(pbr.baseColorFactor.data()));
        material.metallic = float(pbr.metallicFactor);
        material.roughness = float(pbr.roughnessFactor);
        material.doubleSided = context_.model.materials[index].doubleSided;
        const glm::vec4 all(material.baseColorFactor + glm::vec4(material.metallic + material.roughness));
        if (!std::isfinite(all.x + all.y + all.z + all.w)) throw context_.fail(where + " has a non-finite factor");
        material.baseColorFactor = glm::clamp(material.baseColorFactor, 0.0f, 1.0f);
        material.metallic = std::clamp(material.metallic, 0.0f, 1.0f);
        material.roughness = std::clamp(material.roughness, 0.0f, 1.0f);
        const tinygltf::TextureInfo& textureInfo = pbr.baseColorTexture;
        if (textureInfo.index < 0) return material;
        if (textureInfo.texCoord != 0) {
            context_.note(where + " samples its base color with TEXCOORD_" + std::to_string(textureInfo.texCoord) +
                          ", which is not loaded; texture ignored");
            return material;
        }
        if (size_t(textureInfo.index) >= context_.model.textures.size())
            throw context_.fail(where + " refers to a missing texture");
        const tinygltf::Texture& gltfTexture = context_.model.textures[size_t(textureInfo.index)];
        const int image = gltfTexture.source;
        if (image < 0 || size_t(image) >= context_.model.images.size())
            throw context_.fail(where + " refers to a texture without an image");
        if (gltfTexture.sampler >= 0) {
            if (size_t(gltfTexture.sampler) >= context_.model.samplers.size())
                throw context_.fail(where + " refers to a missing sampler");
            const tinygltf::Sampler& sampler = context_.model.samplers[size_t(gltfTexture.sampler)];
            const std::string samplerName = "sampler " + std::to_string(gltfTexture.sampler);
            material.wrapU = wrapMode(context_, sampler.wrapS, samplerName + " wrapS");
            material.wrapV = wrapMode(context_, sampler.wrapT, samplerName + " wrapT");
        }
        material.baseColorTexture = texture(size_t(image));
        return material;
    }

private:
    int texture(size_t imageIndex) {
        if (textureOfImage_[imageIndex] >= 0) return textureOfImage_[imageIndex];
        const tinygltf::Image& image = context_.model.images[imageIndex];
        const std::string where = "image " + std::to_string(imageIndex) + (image.uri.empty() ? "" : " ('" + image.uri + "')");
        if (image.image.empty()) throw context_.fail(where + " could not be loaded");
        const size_t bytesPerChannel = image.bits == 16 ? 2 : 1;
        const size_t texelCount = size_t(image.width) * size_t(image.height);
        if (image.component != 4 || (image.bits != 8 && image.bits != 16) ||
            image.image.size() != texelCount * 4 * bytesPerChannel) {
            throw context_.fail(where + " decoded to an unexpected layout");
        }
        TextureRGBA8 texture{uint32_t(image.width), uint32_t(image.height), std::vector<uint8_t>(texelCount * 4)};
        for (size_t i = 0; i < texture.texels.size(); ++i) {
            // Little-endian 16-bit channels: the high byte is the 8-bit value.
            texture.texels[i] = image.image[i * bytesPerChannel + bytesPerChannel - 1];
        }
        textureOfImage_[imageIndex] = int(textures_.size());
        textures_.push_back(std::move(texture));
        return textureOfImage_[imageIndex];
    }

    const ModelContext& context_;
    std::vector<TextureRGBA8>& textures_;
    std::vector<int> textureOfImage_;
};

}  // namespace

void convertMaterials(const ModelContext& context, Scene& scene) {
    MaterialConverter converter(context, scene.textures);
    for (size_t i = 0; i < context.model.materials.size(); ++i) scene.materials.push_back(converter.convert(i));
}

}  // namespace lw::gltf
