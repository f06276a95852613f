#include "lighting_pass.hpp"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <vector>

#include "lightwarp/environment_map.hpp"
#include "lightwarp/error.hpp"

namespace lw {
namespace {

constexpr VkDeviceSize kLightsOffset = sizeof(LightingFrameHeader);

// What a lighting frame depends on besides the frame number and the graph (whose rebuild
// resets the accumulation anyway): the camera as the pass sees it, the node's parameters
// (LightingNodeSettings::parametersText), the identities of the scene and the environment,
// the tile's window and the host's accumulation epoch.
std::string accumulationKey(const ViewUniforms& view, const glm::mat4& worldToView, const std::string& params,
                            const FrameInputs& inputs, uint64_t environmentId) {
    std::string key(sizeof view + sizeof worldToView + sizeof(uint64_t) + sizeof inputs.scene + sizeof inputs.window +
                        sizeof inputs.accumulationEpoch,
                    '\0');
    char* out = key.data();
    std::memcpy(out, &view, sizeof view);
    std::memcpy(out += sizeof view, &worldToView, sizeof worldToView);
    std::memcpy(out += sizeof worldToView, &environmentId, sizeof environmentId);
    std::memcpy(out += sizeof environmentId, &inputs.scene, sizeof inputs.scene);
    std::memcpy(out += sizeof inputs.scene, &inputs.window, sizeof inputs.window);
    std::memcpy(out + sizeof inputs.window, &inputs.accumulationEpoch, sizeof inputs.accumulationEpoch);
    return key + params;
}

}  // namespace

GpuLight toViewSpace(const WorldLight& light, const glm::mat4& view) {
    GpuLight gpu;
    gpu.type = light.type;
    gpu.vector = light.type == LightType::Point ? glm::vec3(view * glm::vec4(light.vector, 1.0f))
                                                : glm::normalize(glm::mat3(view) * light.vector);
    gpu.radiance = light.color * light.intensity;
    return gpu;
}

GpuLight toViewSpace(const EnvironmentLight& light, float intensity, const glm::mat4& view) {
    GpuLight gpu =
        toViewSpace({LightType::Directional, glm::vec3(light.direction), glm::vec3(light.irradiance), intensity}, view);
    gpu.spread = static_cast<float>(light.spread);  // its cluster widens a glossy lobe
    return gpu;
}

bool LightingPass::changesGraph(const ParamInfo& param) const {
    if (param.name == "exponent") return settings_.controlExponent() != controlExponent_;
    if (param.name == "env_samples") return (settings_.environmentSamples > 0) != environment_;
    if (param.name == "scaling") return (settings_.scaling > 0.0f) != scaling_;
    return param.changesGraph;
}

void LightingPass::setup(NodeSetup& setup, const Node& node) {
    RenderGraph& graph = setup.graph();
    Build build{.bound = resources_.bind(setup, settings_, warping_), .inputs = &setup.frameInputs(), .nodeLabel = node.label()};
    const LightingResources::Bindings& bound = build.bound;
    controlExponent_ = bound.controlExponent;
    environment_ = bound.environmentTerm;
    scaling_ = bound.scaling;

    const auto import = [&](const std::string& part, const Image& image, const ExternalState& state) {
        const std::string name = setup.scoped(part);
        graph.importImage(name, image, state, state);
        return name;
    };
    const ExternalState sampled{VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    const std::string environment = import("environment", bound.environment->image(), sampled);
    const std::string residual = import("environment_residual", bound.residual->image(), sampled);
    const std::string filtered = import("environment_filtered", *bound.filtered, sampled);
    const std::string residualFiltered = import("environment_residual_filtered", *bound.residualFiltered, sampled);
    const std::string litSphere = bound.litSphere ? import("lit_sphere", *bound.litSphere, sampled) : std::string();
    const std::string litSphereConcave =
        bound.litSphereConcave ? import("lit_sphere_concave", *bound.litSphereConcave, sampled) : std::string();
    const std::string curvature =
        bound.flatCurvature ? import("flat_curvature", *bound.flatCurvature, sampled) : setup.input("curvature");
    if (curvature.empty())
        throw Error(node.label() + ": " + (bound.scaling ? "`scaling` > 0" : "`lit_spheres` = pair") +
                    " needs the `curvature` input (a ShapeAnalysis output)");
    const std::string normal = setup.input("normal");
    const std::string depth = setup.input("depth");
    const std::string albedo = setup.input("albedo");
    const std::string output = setup.output("color");
    graph.addPass(setup.scoped(), PassQueue::Compute, [&](PassBuilder& builder) {
        build.normal = builder.readImage(normal, ResourceUse::SampledRead);
        build.depth = builder.readImage(depth, ResourceUse::SampledRead);
        build.albedo = builder.readImage(albedo, ResourceUse::SampledRead);
        build.curvature = builder.readImage(curvature, ResourceUse::SampledRead);
        build.environment = builder.readImage(environment, ResourceUse::SampledRead);
        build.residual = builder.readImage(residual, ResourceUse::SampledRead);
        build.filtered = builder.readImage(filtered, ResourceUse::SampledRead);
        build.residualFiltered = builder.readImage(residualFiltered, ResourceUse::SampledRead);
        if (!litSphere.empty()) build.litSphere = builder.readImage(litSphere, ResourceUse::SampledRead);
        if (!litSphereConcave.empty()) build.litSphereConcave = builder.readImage(litSphereConcave, ResourceUse::SampledRead);
        build.output =
            builder.createImage(output, {ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT, 1, /*keepContent=*/true},
                                ResourceUse::StorageReadWrite);
        return [this, build](PassContext& ctx) { record(ctx, build); };
    });
}

void LightingPass::record(PassContext& ctx, const Build& build) {
    const LightingNodeSettings& settings = settings_;
    const LightingResources::Bindings& bound = build.bound;
    for (const ImageHandle input : {build.normal, build.depth, build.albedo}) ctx.requireOutputExtent(input, build.nodeLabel);
    if (!bound.flatCurvature) ctx.requireOutputExtent(build.curvature, build.nodeLabel);  // else a 1x1 stand-in
    const Extent extent = ctx.outputExtent();
    const FrameInputs& inputs = *build.inputs;
    const glm::mat4 view = inputs.camera.view();
    // The environment's lights belong to the environment term: none without it (env_samples 0).
    const int lightCount = environmentLightCount(settings.environmentLights, bound.material);
    const bool split = lightCount > 0 && settings.environmentSamples > 0;
    static const EnvironmentLights none;
    const EnvironmentLights& extracted = split ? resources_.environmentLights(*bound.environment, lightCount) : none;
    const size_t records = settings.lights.size() + extracted.lights.size() + extracted.children.size();
    const Buffer& buffer =
        resources_.frameBuffer(ctx.context(), ctx.frameIndex(), kLightsOffset + sizeof(GpuLight) * std::max<size_t>(records, 1));
    auto* bytes = static_cast<std::byte*>(buffer.mapped());
    LightingFrameHeader header;
    header.viewToWorld = glm::mat4(glm::transpose(glm::mat3(view)));
    if (settings.warp) header.warpWeight = static_cast<int32_t>(settings.warp->weight);
    header.controlExponent = static_cast<float>(bound.controlExponent);
    header.scalingEnhancement = settings.scaling;
    header.scalingInvert = settings.scalingInvert ? 1 : 0;
    header.litSphereTransition = settings.transition;
    LightingConstants constants;
    const glm::uvec2 image = inputs.window.image({extent.width, extent.height});
    constants.view = ViewUniforms::from(inputs.camera, image.x, image.y);
    header.pixelOrigin = inputs.window.origin;
    // New memory (a compile, a resize) holds no running mean to continue.
    if (!ctx.keptFromLastFrame(build.output)) resources_.accumulation().reset();
    const ProgressiveAccumulation::Frame frame = resources_.accumulation().next(
        settings.accumulate, accumulationKey(constants.view, view, settings.parametersText, inputs, bound.environment->id()),
        inputs.frameNumber + settings.seedOffset);
    header.accumulationIndex = frame.index;
    header.environmentLightBegin = static_cast<int32_t>(settings.lights.size());
    std::memcpy(bytes, &header, sizeof header);
    // The user's lights, then the environment's (times env_intensity) and their children, in view space.
    std::byte* nextLight = bytes + kLightsOffset;
    const auto write = [&](const GpuLight& light) {
        std::memcpy(nextLight, &light, sizeof light);
        nextLight += sizeof light;
    };
    for (const WorldLight& light : settings.lights) write(toViewSpace(light, view));
    for (const EnvironmentLight& light : extracted.lights) write(toViewSpace(light, settings.environmentIntensity, view));
    for (const EnvironmentLight& light : extracted.children) write(toViewSpace(light, settings.environmentIntensity, view));

    constants.lightCount = static_cast<int32_t>(settings.lights.size() + extracted.lights.size());
    constants.environmentSamples = settings.environmentSamples;
    constants.seed = frame.seed;
    constants.exponent = settings.exponent;
    constants.bands = settings.bands;
    constants.environmentIntensity = settings.environmentIntensity;
    constants.sigma = settings.scale;
    if (const std::optional<WarpSettings>& warp = settings.warp) {
        constants.warp = warp->enabled ? 1 : 0;
        constants.alpha = warp->strength;
        constants.c0 = warp->sensitivity;
        constants.profile = static_cast<int32_t>(warp->profile);
    }
    // The frame's environment sample pool, in view space (none for the forward form and the mirror).
    const MaterialParams material{bound.material, constants.exponent, constants.bands};
    const int blockSize =
        constants.environmentSamples > 0 ? environmentPoolBlockSize(bound.form, constants.environmentSamples, material) : 0;
    const size_t poolEntries = size_t(kPoolGroups) * kPoolFrames * static_cast<size_t>(blockSize);
    const Buffer& poolBuffer =
        resources_.poolBuffer(ctx.context(), ctx.frameIndex(), sizeof(GpuEnvironmentSample) * std::max<size_t>(poolEntries, 1));
    if (blockSize > 0) {
        const std::vector<EnvironmentPoolSample>& pool =
            resources_.poolSamples(split ? *bound.residual : *bound.environment, blockSize,
                                   environmentPoolScramble(settings.seedOffset, frame.seed - settings.seedOffset,
                                                           static_cast<uint32_t>(std::max(frame.index, 0))));
        const glm::dmat3 worldToView(glm::mat3{view});
        auto* entry = static_cast<GpuEnvironmentSample*>(poolBuffer.mapped());
        for (const EnvironmentPoolSample& sample : pool)
            *entry++ = {glm::vec3(worldToView * sample.direction), float(sample.pdf), glm::vec3(sample.radiance), 0.0f};
    }
    const VkSampler texels = bound.sampler->handle();
    const VkSampler environmentTexels = bound.environment->sampler();
    std::vector<DescriptorResource> resources{
        ctx.sampledImage("normals", build.normal, texels),
        ctx.sampledImage("depths", build.depth, texels),
        ctx.sampledImage("albedos", build.albedo, texels),
        ctx.sampledImage("curvature", build.curvature, texels),
        ctx.sampledImage("environment", build.environment, environmentTexels),
        ctx.sampledImage("residual", split ? build.residual : build.environment, environmentTexels),
        ctx.sampledImage("filtered", split ? build.residualFiltered : build.filtered, environmentTexels),
        ctx.storageImage("color", build.output),  // read back while accumulating
        DescriptorResource::buffer("frameData", buffer.handle()),
        DescriptorResource::buffer("environmentTables", (split ? bound.residualSampling : bound.sampling)->tables.handle()),
        DescriptorResource::buffer("environmentSamples", poolBuffer.handle())};
    if (bound.litSphere) resources.push_back(ctx.sampledImage("litSphere", build.litSphere, bound.litSphereSampler->handle()));
    if (bound.litSphereConcave)
        resources.push_back(ctx.sampledImage("litSphereConcave", build.litSphereConcave, bound.litSphereSampler->handle()));
    bound.pipeline->dispatch(ctx.cmd(), ctx.descriptors(), resources, constants, extent.width, extent.height);
}

}  // namespace lw
