#pragma once
// A lat-long environment map on the GPU: RGBA16F with a full mip chain (built on the GPU),
// left in SHADER_READ_ONLY_OPTIMAL for sampling, plus the CPU copy of level 0 for
// importance-sampling tables. Created from a file (through image_io) or the procedural sky.
#include <cstdint>
#include <filesystem>
#include <memory>

#include "lightwarp/image_io.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

class Context;
class ShaderCompiler;

class EnvironmentMap {
public:
    // Throws lw::Error naming the file for unreadable, truncated, huge or non-2:1 maps.
    static std::unique_ptr<EnvironmentMap> load(const Context& context, ShaderCompiler& compiler,
                                                const std::filesystem::path& file);
    static std::unique_ptr<EnvironmentMap> proceduralSky(const Context& context, ShaderCompiler& compiler, uint32_t width = 512);
    EnvironmentMap(const Context& context, ShaderCompiler& compiler, ImageRGBA32F pixels, std::string name);

    const Image& image() const { return image_; }
    // Trilinear, u repeats (longitude), v clamps.
    VkSampler sampler() const { return sampler_.handle(); }
    uint32_t mipLevels() const { return image_.desc().mipLevels; }
    const ImageRGBA32F& pixels() const { return pixels_; }
    // What the GPU samples for a texel value of `pixels`: rounded to the nearest half float,
    // clamped to the largest finite one.
    static float sampledValue(float value);
    const std::string& name() const { return name_; }
    // Unique among the maps of this process, never reused: a cache key that a new map
    // created at a freed map's address cannot collide with.
    uint64_t id() const { return id_; }

private:
    uint64_t id_;
    ImageRGBA32F pixels_;
    std::string name_;
    Image image_;
    Sampler sampler_;
};

}  // namespace lw
