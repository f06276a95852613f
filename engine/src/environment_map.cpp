#include "lightwarp/environment_map.hpp"

#include <algorithm>
#include <atomic>

#include <glm/gtc/packing.hpp>

#include "lightwarp/barriers.hpp"
#include "lightwarp/context.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/state_hash.hpp"

namespace lw {
namespace {

constexpr float kLargestHalf = 65504.0f;
constexpr VkImageUsageFlags kUsage =
    VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;

constexpr ImageAccessState kMipWritten{VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                       VK_IMAGE_LAYOUT_GENERAL};
constexpr ImageAccessState kMipRead{VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT,
                                    VK_IMAGE_LAYOUT_GENERAL};
// Whoever samples the map later (any stage, any submission) sees the finished chain.
constexpr ImageAccessState kReadyToSample{VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_MEMORY_READ_BIT,
                                          VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};

// Checked before the GPU image is sized from it.
ImageRGBA32F checkedLatLong(ImageRGBA32F pixels, const std::string& name) {
    requireLatLong(pixels, name);
    if (pixels.texels.size() != size_t(pixels.width) * pixels.height * 4)
        throw Error("environment map " + name + ": " + std::to_string(pixels.texels.size()) + " values for " +
                    std::to_string(pixels.width) + " x " + std::to_string(pixels.height) + " RGBA texels");
    return pixels;
}

// Round to nearest half; the clamp keeps values just above 65504 from rounding to infinity.
uint16_t toHalf(float value) { return glm::packHalf1x16(std::clamp(value, -kLargestHalf, kLargestHalf)); }

std::vector<uint16_t> toHalf(const std::vector<float>& values) {
    std::vector<uint16_t> halves(values.size());
    std::transform(values.begin(), values.end(), halves.begin(), [](float value) { return toHalf(value); });
    return halves;
}

// Each level from the previous one, in one submission; every level ends ready to sample.
void buildMips(const Context& context, ShaderCompiler& compiler, const Image& image) {
    const ComputePipeline downsample(context, compiler, "environment_downsample.comp");
    DescriptorArena arena(context);
    const uint32_t levels = image.desc().mipLevels;
    context.submitAndWait([&](VkCommandBuffer cmd) {
        for (uint32_t level = 1; level < levels; ++level) {
            if (level > 1) {
                const VkImageMemoryBarrier2 written =
                    imageBarrier(image.handle(), image.aspect(), kMipWritten, kMipRead, level - 1, 1);
                pipelineBarrier(cmd, &written, 1);
            }
            downsample.dispatchBytes(cmd, arena,
                                     {DescriptorResource::storageImage("source", image.mipView(level - 1), image.format()),
                                      DescriptorResource::storageImage("destination", image.mipView(level), image.format())},
                                     nullptr, 0, std::max(1u, image.width() >> level), std::max(1u, image.height() >> level), 1);
        }
        // Every level was last touched by a compute dispatch (the last one written, the others read).
        const VkImageMemoryBarrier2 ready = imageBarrier(image.handle(), image.aspect(), kMipWritten, kReadyToSample);
        pipelineBarrier(cmd, &ready, 1);
    });
}

}  // namespace

std::unique_ptr<EnvironmentMap> EnvironmentMap::load(const Context& context, ShaderCompiler& compiler,
                                                     const std::filesystem::path& file) {
    return std::make_unique<EnvironmentMap>(context, compiler, loadImageRGBA32F(file), file.string());
}

std::unique_ptr<EnvironmentMap> EnvironmentMap::proceduralSky(const Context& context, ShaderCompiler& compiler, uint32_t width) {
    return std::make_unique<EnvironmentMap>(context, compiler, makeProceduralSky(width, width / 2), "procedural sky");
}

EnvironmentMap::EnvironmentMap(const Context& context, ShaderCompiler& compiler, ImageRGBA32F pixels, std::string name)
    : id_(uniqueObjectId()),
      pixels_(checkedLatLong(std::move(pixels), name)),
      name_(std::move(name)),
      image_(context,
             {pixels_.width, pixels_.height, VK_FORMAT_R16G16B16A16_SFLOAT, kUsage, fullMipCount(pixels_.width, pixels_.height)},
             "environment " + name_),
      sampler_(context, /*linear=*/true, /*repeatU=*/true, "environment " + name_) {
    // GENERAL for every level: the mip build loads and stores them as storage images.
    uploadImage(context, image_, asBytes(toHalf(pixels_.texels)), VK_IMAGE_LAYOUT_GENERAL);
    buildMips(context, compiler, image_);
}

float EnvironmentMap::sampledValue(float value) { return glm::unpackHalf1x16(toHalf(value)); }

}  // namespace lw
