#include "lightwarp/lit_sphere.hpp"

#include <cmath>

#include <glm/gtc/packing.hpp>

#include "lightwarp/error.hpp"
#include "lightwarp/radiance_scaling.hpp"

namespace lw {
namespace {
constexpr uint32_t kProceduralSize = 256;
// A lit sphere is a picture of one sphere: beyond 8K a file is more likely a mistake.
constexpr uint32_t kMaxSize = 8192;

ImageRGBA32F proceduralLitSphere(bool convex) {
    ImageRGBA32F image{kProceduralSize, kProceduralSize, {}, 0};
    image.texels.resize(size_t(kProceduralSize) * kProceduralSize * 4);
    for (uint32_t y = 0; y < kProceduralSize; ++y)
        for (uint32_t x = 0; x < kProceduralSize; ++x) {
            const glm::vec2 uv((x + 0.5f) / kProceduralSize, 1.0f - (y + 0.5f) / kProceduralSize);
            const glm::vec3 rgb = convex ? radianceConvexSphere(uv) : radianceConcaveSphere(uv);
            float* texel = &image.texels[(size_t(y) * kProceduralSize + x) * 4];
            texel[0] = rgb.r, texel[1] = rgb.g, texel[2] = rgb.b, texel[3] = 1.0f;
        }
    return image;
}

Image uploadLitSphere(const Context& context, const ImageRGBA32F& pixels, const std::string& name) {
    std::vector<uint16_t> halves(pixels.texels.size());
    for (size_t i = 0; i < halves.size(); ++i) halves[i] = glm::packHalf1x16(i % 4 == 3 ? 1.0f : pixels.texels[i]);
    Image image(context,
                ImageDesc{pixels.width, pixels.height, VK_FORMAT_R16G16B16A16_SFLOAT,
                          VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, 1},
                name);
    uploadImage(context, image, asBytes(halves), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    return image;
}

}  // namespace

ImageRGBA32F loadLitSphere(const std::string& path, const std::string& what) {
    ImageRGBA32F pixels;
    try {
        pixels = loadImageRGBA32F(path, ImageLoadLimits{kMaxSize, kMaxSize, uint64_t{kMaxSize} * kMaxSize});
    } catch (const Error& error) {
        throw Error(what + ": " + error.what());
    }
    const std::string named = what + " '" + path + "'";
    if (pixels.width != pixels.height)
        throw Error(named + " is " + std::to_string(pixels.width) + "x" + std::to_string(pixels.height) +
                    ", not square: a lit sphere is a picture of a sphere that fills it");
    for (size_t i = 0; i < pixels.texels.size(); ++i)
        if (i % 4 != 3 && !std::isfinite(pixels.texels[i]))
            throw Error(named + " holds a non-finite value at texel " + std::to_string(i / 4));
    return pixels;
}

const Image& LitSpheres::picture(const Context& context, const std::string& path, bool convex, const std::string& what) {
    const std::string key = path.empty() ? std::string(convex ? "procedural convex" : "procedural concave") : path;
    auto found = pictures_.find(key);
    if (found == pictures_.end()) {
        const ImageRGBA32F pixels = path.empty() ? proceduralLitSphere(convex) : loadLitSphere(path, what);
        found = pictures_.emplace(key, uploadLitSphere(context, pixels, "lit sphere " + key)).first;
    }
    return found->second;
}

const Sampler& LitSpheres::sampler(const Context& context) {
    if (!sampler_.handle())
        sampler_ =
            Sampler(context, true, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, "lit sphere");
    return sampler_;
}

}  // namespace lw
