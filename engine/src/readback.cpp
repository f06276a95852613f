#include "lightwarp/readback.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/gtc/packing.hpp>

#include "lightwarp/error.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

std::vector<float> texelsToRGBA32F(VkFormat format, std::span<const std::byte> texels, size_t texelCount) {
    uint32_t channels = 0;
    enum class Kind { Float32, Float16, Unorm8, Srgb8 } kind;
    switch (format) {
        case VK_FORMAT_R32_SFLOAT: channels = 1, kind = Kind::Float32; break;
        case VK_FORMAT_R32G32_SFLOAT: channels = 2, kind = Kind::Float32; break;
        case VK_FORMAT_R32G32B32A32_SFLOAT: channels = 4, kind = Kind::Float32; break;
        case VK_FORMAT_R16_SFLOAT: channels = 1, kind = Kind::Float16; break;
        case VK_FORMAT_R16G16_SFLOAT: channels = 2, kind = Kind::Float16; break;
        case VK_FORMAT_R16G16B16A16_SFLOAT: channels = 4, kind = Kind::Float16; break;
        case VK_FORMAT_R8_UNORM: channels = 1, kind = Kind::Unorm8; break;
        case VK_FORMAT_R8G8_UNORM: channels = 2, kind = Kind::Unorm8; break;
        case VK_FORMAT_R8G8B8A8_UNORM: channels = 4, kind = Kind::Unorm8; break;  // the codes as they are
        case VK_FORMAT_R8G8B8A8_SRGB: channels = 4, kind = Kind::Srgb8; break;    // decoded, as a sampler reads it
        default: throw Error(std::string("cannot read back images of format ") + formatName(format));
    }
    if (texels.size() < texelCount * formatTexelSize(format)) throw Error("readback: too few bytes for the image");
    std::vector<float> rgba(texelCount * 4);
    for (size_t t = 0; t < texelCount; ++t) {
        float value[4] = {0, 0, 0, 1};
        for (uint32_t c = 0; c < channels; ++c) {
            const size_t at = t * channels + c;
            if (kind == Kind::Float32)
                std::memcpy(&value[c], texels.data() + at * 4, 4);
            else if (kind == Kind::Float16) {
                uint16_t half;
                std::memcpy(&half, texels.data() + at * 2, 2);
                value[c] = glm::unpackHalf1x16(half);
            } else {
                value[c] = std::to_integer<uint8_t>(texels[at]) / 255.0f;
                if (kind == Kind::Srgb8 && c < 3)
                    value[c] = value[c] <= 0.04045f ? value[c] / 12.92f : std::pow((value[c] + 0.055f) / 1.055f, 2.4f);
            }
        }
        std::copy(value, value + 4, rgba.begin() + t * 4);
    }
    return rgba;
}

ImageRGBA32F readImageRGBA32F(const Context& context, const Image& image, VkImageLayout currentLayout, uint32_t mipLevel) {
    const auto bytes = readImage(context, image, currentLayout, mipLevel);
    ImageRGBA32F result;
    result.width = std::max(1u, image.width() >> mipLevel);
    result.height = std::max(1u, image.height() >> mipLevel);
    result.texels = texelsToRGBA32F(image.format(), bytes, size_t(result.width) * result.height);
    return result;
}

}  // namespace lw
