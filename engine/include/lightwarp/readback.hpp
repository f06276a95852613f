#pragma once
// Reading GPU images back as float RGBA, whatever their format: for image outputs,
// AOVs and tests.
#include <cstdint>
#include <span>
#include <vector>

#include <vulkan/vulkan.h>

#include "lightwarp/image_io.hpp"

namespace lw {

class Context;
class Image;

// Texels of `format` widened to RGBA float (missing channels: 0, alpha 1; UNORM to 0..1).
std::vector<float> texelsToRGBA32F(VkFormat format, std::span<const std::byte> texels, size_t texelCount);
ImageRGBA32F readImageRGBA32F(const Context& context, const Image& image, VkImageLayout currentLayout, uint32_t mipLevel = 0);

}  // namespace lw
