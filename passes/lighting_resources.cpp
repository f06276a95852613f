#include "lighting_resources.hpp"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string>

#include <glm/gtc/packing.hpp>

#include "lighting_blocks.hpp"
#include "lighting_node_settings.hpp"
#include "lightwarp/context.hpp"
#include "lightwarp/environment_cosine_power.hpp"
#include "lightwarp/node.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {
namespace {

// lighting.comp's EnvironmentTables buffer for `distribution`: width, height (uint32), then
// as floats the marginal and the conditional CDFs.
std::vector<std::byte> environmentTableBytes(const EnvironmentDistribution& distribution) {
    std::vector<float> values;
    for (const double value : distribution.marginal()) values.push_back(static_cast<float>(value));
    for (const double value : distribution.conditional()) values.push_back(static_cast<float>(value));
    const uint32_t size[2] = {distribution.width(), distribution.height()};
    std::vector<std::byte> bytes(sizeof size + values.size() * sizeof(float));
    std::memcpy(bytes.data(), size, sizeof size);
    std::memcpy(bytes.data() + sizeof size, values.data(), values.size() * sizeof(float));
    return bytes;
}

// buffers[slot], (re)made host-visible with room for `needed` bytes: at least twice its last
// size, so that a growing light list or pool does not remake it every frame.
const Buffer& slotBuffer(const Context& context, std::vector<Buffer>& buffers, uint32_t slot, VkDeviceSize needed,
                         const std::string& name) {
    if (slot >= buffers.size()) buffers.resize(slot + 1);
    Buffer& buffer = buffers[slot];
    if (buffer.handle() == VK_NULL_HANDLE || buffer.size() < needed)
        buffer = Buffer(context,
                        {std::max(needed, 2 * buffer.size()), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryLocation::HostVisible},
                        name + " " + std::to_string(slot));
    return buffer;
}

}  // namespace

LightingResources::EnvironmentSampling::EnvironmentSampling(const Context& context, const EnvironmentMap& environment)
    : distribution(environment.pixels()) {
    const std::vector<std::byte> bytes = environmentTableBytes(distribution);
    // TRANSFER_SRC: tests read the tables and the filtered maps back.
    tables = Buffer(
        context,
        {bytes.size(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
         MemoryLocation::Device},
        "environment tables (" + environment.name() + ")");
    uploadBuffer(context, tables, bytes);
}

LightingResources::Bindings LightingResources::bind(const NodeSetup& setup, const LightingNodeSettings& settings, bool warping) {
    const Context& context = setup.context();
    Bindings bound;
    if (!sampler_) sampler_ = std::make_unique<Sampler>(context, /*linear=*/false, /*repeatU=*/false, setup.scoped("sampler"));
    bound.sampler = sampler_.get();
    bound.material = settings.material;
    bound.form = settings.variantForm();
    bound.environmentTerm = settings.environmentSamples > 0;
    bound.scaling = settings.scaling > 0.0f;
    bound.litSpherePair = settings.material == ShadingModel::LitSphere && settings.litSpherePair;
    bound.pipeline = &pipeline(context, setup.compiler(),
                               {bound.material, bound.form, warping, bound.environmentTerm, bound.scaling, bound.litSpherePair});

    bound.environment = setup.frameInputs().environment;
    if (!bound.environment) {
        if (!fallbackSky_) fallbackSky_ = EnvironmentMap::proceduralSky(context, setup.compiler());
        bound.environment = fallbackSky_.get();
    }
    // The tables, built whatever the form is (the background and the mirror need none, but a
    // form's variant binds them all).
    bound.sampling = &environmentSampling(context, *bound.environment);
    bound.residual = &residual(context, setup.compiler(), *bound.environment);
    bound.residualSampling = &environmentSampling(context, *bound.residual);
    // An `exponent` that moves controlExponent rebuilds the graph (LightingPass::changesGraph).
    // Without a control variate (m = 0) its weight is 0 and the irradiance stands in.
    bound.controlExponent = settings.controlExponent();
    const bool controlVariate = bound.form == EnvironmentForm::Mis;
    const int filterExponent = std::max(bound.controlExponent, 1);
    bound.filtered = controlVariate ? &filteredMap(context, *bound.environment, filterExponent) : &bound.environment->image();
    bound.residualFiltered = controlVariate ? &filteredMap(context, *bound.residual, filterExponent) : &bound.residual->image();

    accumulation_.reset();
    if (!warping && !bound.scaling && !bound.litSpherePair)
        bound.flatCurvature = &flatCurvature(context, setup.scoped("flat curvature"));
    if (settings.material == ShadingModel::LitSphere) {
        bound.litSphere = &litSpheres_.picture(context, settings.litSphere, true, settings.nodeLabel + ": lit_sphere");
        if (bound.litSpherePair)
            bound.litSphereConcave =
                &litSpheres_.picture(context, settings.litSphereConcave, false, settings.nodeLabel + ": lit_sphere_concave");
        bound.litSphereSampler = &litSpheres_.sampler(context);
    }
    return bound;
}

const ComputePipeline& LightingResources::pipeline(const Context& context, ShaderCompiler& compiler, const Variant& variant) {
    std::unique_ptr<ComputePipeline>& pipeline = pipelines_[variant];
    if (!pipeline)
        pipeline = std::make_unique<ComputePipeline>(
            context, compiler, "lighting.comp",
            ShaderDefines{{"LW_MATERIAL", std::to_string(int(variant.material))},
                          {"LW_FORM", std::to_string(int(variant.form))},
                          {"LW_WARP", variant.warping ? "1" : "0"},
                          {"LW_ENVIRONMENT", variant.environmentTerm ? "1" : "0"},
                          {"LW_SCALING", variant.scaling ? "1" : "0"},
                          {"LW_LIT_SPHERE_PAIR", variant.litSpherePair ? "1" : "0"}},
            HostBlockLayouts{lightingConstantsLayout(),
                             {{"FrameData", frameDataLayout()}, {"EnvironmentSamples", environmentSamplesLayout()}}});
    return *pipeline;
}

const LightingResources::EnvironmentSampling& LightingResources::environmentSampling(const Context& context,
                                                                                     const EnvironmentMap& environment) {
    auto found = environmentSampling_.find(environment.id());
    if (found == environmentSampling_.end())
        found = environmentSampling_.try_emplace(environment.id(), context, environment).first;
    return found->second;
}

const Image& LightingResources::filteredMap(const Context& context, const EnvironmentMap& environment, int exponent) {
    auto found = filteredMaps_.find({environment.id(), exponent});
    if (found == filteredMaps_.end()) {
        const ImageRGBA32F map = environmentCosinePower(environment.pixels(), exponent);
        std::vector<uint16_t> halves(map.texels.size());  // exact: the map holds half values
        std::transform(map.texels.begin(), map.texels.end(), halves.begin(), [](float v) { return glm::packHalf1x16(v); });
        Image image(context,
                    ImageDesc{map.width, map.height, VK_FORMAT_R16G16B16A16_SFLOAT,
                              VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, 1},
                    "cosine power " + std::to_string(exponent) + " (" + environment.name() + ")");
        uploadImage(context, image, asBytes(halves), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
        found = filteredMaps_.emplace(std::pair{environment.id(), exponent}, std::move(image)).first;
    }
    return found->second;
}

const EnvironmentMap& LightingResources::residual(const Context& context, ShaderCompiler& compiler,
                                                  const EnvironmentMap& environment) {
    EnvironmentSplit& split = environmentSplits_[environment.id()];
    if (!split.residual) {
        split.threshold = kEnvironmentThresholdFactor * environmentMeanLuminance(environment.pixels());
        split.residual = std::make_unique<EnvironmentMap>(
            context, compiler, environmentResidual(environment.pixels(), split.threshold), environment.name() + " residual");
    }
    return *split.residual;
}

const EnvironmentLights& LightingResources::environmentLights(const EnvironmentMap& environment, int count) {
    EnvironmentSplit& split = environmentSplits_.at(environment.id());
    if (split.lightCount != count) {
        split.lights = lw::environmentLights(environment.pixels(), split.threshold, count);
        split.lightCount = count;
    }
    return split.lights;
}

const std::vector<EnvironmentPoolSample>& LightingResources::poolSamples(const EnvironmentMap& map, int blockSize,
                                                                         glm::uvec2 scramble) {
    if (pool_.mapId != map.id() || pool_.blockSize != blockSize || pool_.scramble != scramble) {
        const EnvironmentSampling& sampling = environmentSampling_.at(map.id());
        pool_ = {map.id(), blockSize, scramble, {}};
        const uint32_t entries = kPoolGroups * kPoolFrames * static_cast<uint32_t>(blockSize);
        pool_.samples.reserve(entries);
        // L_i as the GPU samples the map (half floats), without a second copy of the map.
        const ImageRGBA32F& pixels = map.pixels();
        const auto levelZero = [&](glm::dvec2 uv) {
            return latLongBilinear(pixels.width, pixels.height, uv, [&](uint32_t x, uint32_t y) {
                const float* texel = &pixels.texels[(size_t(y) * pixels.width + x) * 4];
                return glm::dvec3(EnvironmentMap::sampledValue(texel[0]), EnvironmentMap::sampledValue(texel[1]),
                                  EnvironmentMap::sampledValue(texel[2]));
            });
        };
        for (uint32_t j = 0; j < entries; ++j)
            pool_.samples.push_back(environmentPoolSample(sampling.distribution, j, scramble, levelZero));
    }
    return pool_.samples;
}

const Buffer& LightingResources::frameBuffer(const Context& context, uint32_t slot, VkDeviceSize bytes) {
    return slotBuffer(context, frameBuffers_, slot, bytes, "lighting frame data");
}

const Buffer& LightingResources::poolBuffer(const Context& context, uint32_t slot, VkDeviceSize bytes) {
    return slotBuffer(context, poolBuffers_, slot, bytes, "environment sample pool");
}

const Image& LightingResources::flatCurvature(const Context& context, const std::string& name) {
    if (!flatCurvature_) {
        flatCurvature_ = std::make_unique<Image>(
            context,
            ImageDesc{1, 1, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, 1},
            name);
        const std::vector<float> zero(4, 0.0f);
        uploadImage(context, *flatCurvature_, asBytes(zero), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    }
    return *flatCurvature_;
}

}  // namespace lw
