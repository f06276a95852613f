#include "lighting_pass.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string_view>

#include <glm/gtc/packing.hpp>

#include "lightwarp/context.hpp"
#include "lightwarp/environment_cosine_power.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {
namespace {

constexpr std::array<const char*, 4> kMaterialNames{"lambert", "glossy", "mirror", "toon"};
constexpr std::array<const char*, 2> kProfileNames{"compress", "signed"};
constexpr std::array<const char*, 2> kWarpWeightNames{"brightness", "jacobian"};        // WarpWeight
constexpr std::array<const char*, 4> kFormNames{"forward", "jacobian", "mis", "auto"};  // EnvironmentForm, then kMaterialForm
static_assert(std::string_view(kFormNames[kMaterialForm]) == "auto");
constexpr VkDeviceSize kLightsOffset = sizeof(LightingFrameHeader);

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

glm::vec3 finiteVec3(const nlohmann::json& entry, const char* key, glm::vec3 fallback, const std::string& where) {
    if (!entry.contains(key)) return fallback;
    const nlohmann::json& value = entry.at(key);
    if (!value.is_array() || value.size() != 3 || !std::all_of(value.begin(), value.end(), [](const nlohmann::json& v) {
            return v.is_number() && std::isfinite(v.get<double>());
        }))
        throw Error(where + ": '" + key + "' must be an array of 3 finite numbers");
    return {value[0].get<float>(), value[1].get<float>(), value[2].get<float>()};
}

// What a lighting frame depends on besides the frame number and the graph (whose rebuild
// resets the accumulation anyway): the camera as the pass sees it, the node's parameters and
// the identities of the scene and the environment.
std::string accumulationKey(const ViewUniforms& view, const glm::mat4& worldToView, const nlohmann::json& params,
                            const FrameInputs& inputs, uint64_t environmentId) {
    std::string key(sizeof view + sizeof worldToView + sizeof(uint64_t) + sizeof inputs.scene, '\0');
    char* out = key.data();
    std::memcpy(out, &view, sizeof view);
    std::memcpy(out += sizeof view, &worldToView, sizeof worldToView);
    std::memcpy(out += sizeof worldToView, &environmentId, sizeof environmentId);
    std::memcpy(out + sizeof environmentId, &inputs.scene, sizeof inputs.scene);
    return key + params.dump();
}

// buffers[slot], (re)made host-visible with room for `needed` bytes. Slot `slot` is recorded only
// after its previous frame completed (FrameLoop waits on the slot's fence; executeAndWait on
// the whole frame), so it may be rewritten or replaced.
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

nlohmann::json defaultLights() {
    return nlohmann::json::array({
        {{"type", "directional"}, {"direction", {-0.45, 0.7, 0.55}}, {"color", {1.0, 0.95, 0.85}}, {"intensity", 2.5}},
        {{"type", "directional"}, {"direction", {0.7, 0.1, 0.35}}, {"color", {0.75, 0.85, 1.0}}, {"intensity", 0.6}},
    });
}

// controlExponent of the node's material and exponent: which cosine-power map its graph binds.
int nodeControlExponent(const Node& node) {
    return controlExponent({static_cast<ShadingModel>(node.enumIndex("material")), node.param<float>("exponent"), 0});
}

}  // namespace

std::vector<WorldLight> parseLights(const nlohmann::json& lights, const std::string& node) {
    const std::string prefix = "node '" + node + "': parameter 'lights'";
    if (!lights.is_array()) throw Error(prefix + " must be a JSON array of light objects");
    if (lights.size() > kMaxLights)
        throw Error(prefix + " has " + std::to_string(lights.size()) + " lights, at most " + std::to_string(kMaxLights));
    std::vector<WorldLight> parsed;
    for (size_t i = 0; i < lights.size(); ++i) {
        const nlohmann::json& entry = lights[i];
        const std::string where = prefix + "[" + std::to_string(i) + "]";
        if (!entry.is_object() || !entry.contains("type") || !entry.at("type").is_string())
            throw Error(where + " must be an object with \"type\": \"directional\" or \"point\"");
        WorldLight light;
        const std::string type = entry.at("type").get<std::string>();
        if (type == "directional") {
            light.type = LightType::Directional;
            const glm::vec3 direction = finiteVec3(entry, "direction", glm::vec3(0.0f), where);
            if (!(glm::dot(direction, direction) > 0.0f)) throw Error(where + ": 'direction' must be a nonzero vector");
            light.vector = glm::normalize(direction);
        } else if (type == "point") {
            light.type = LightType::Point;
            if (!entry.contains("position")) throw Error(where + ": a point light needs 'position'");
            light.vector = finiteVec3(entry, "position", glm::vec3(0.0f), where);
        } else {
            throw Error(where + ": unknown type '" + type + "' (directional or point)");
        }
        light.color = finiteVec3(entry, "color", glm::vec3(1.0f), where);
        if (entry.contains("intensity")) {
            const nlohmann::json& intensity = entry.at("intensity");
            if (!intensity.is_number() || !std::isfinite(intensity.get<double>()))
                throw Error(where + ": 'intensity' must be a finite number");
            light.intensity = intensity.get<float>();
        }
        parsed.push_back(light);
    }
    return parsed;
}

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

std::vector<ParamInfo> shadingParams() {
    return {
        {"lights",
         ParamType::Json,
         defaultLights(),
         std::nullopt,
         std::nullopt,
         {},
         "world-space delta lights: [{\"type\": \"directional\", \"direction\": [x, y, z] (toward the light), "
         "\"color\": [r, g, b], \"intensity\": k} or {\"type\": \"point\", \"position\": [x, y, z], ...}]; a "
         "directional light gives irradiance color * intensity, a point light color * intensity / d^2"},
        {"env_samples",
         ParamType::Int,
         16,
         0.0,
         256.0,
         {},
         "environment directions per pixel drawn from the BRDF lobe (0: no environment lighting; the mirror uses one)"},
        {"env_lights",
         ParamType::Int,
         kMaterialEnvironmentLights,
         double(kMaterialEnvironmentLights),
         double(kMaxEnvironmentLights),
         {},
         "directional lights extracted from the environment's texels brighter than 0.7 x its mean luminance, "
         "evaluated exactly like the delta lights while the environment samples see only the bounded residual "
         "(-1: the material's count, 32 for lambert, 128 for glossy and toon, none for the mirror; 0: the whole map "
         "is sampled, the exact path; the mirror always reflects the whole map)"},
        {"env_intensity", ParamType::Float, 1.0, 0.0, 1e4, {}, "scale of the environment radiance (background included)"},
        {"material",
         ParamType::Enum,
         "lambert",
         std::nullopt,
         std::nullopt,
         {kMaterialNames.begin(), kMaterialNames.end()},
         "BRDF: lambert (albedo / pi), glossy (normalized Phong, colored by albedo), mirror (albedo L_i(r)), toon "
         "(albedo / pi times the banded cosine); the shader is compiled per material",
         true},
        {"exponent",
         ParamType::Float,
         32.0,
         0.0,
         1e4,
         {},
         "Phong exponent of the glossy material; a change that moves its nearest power of 2 (the control variate's "
         "map) rebuilds the render graph"},
        {"bands", ParamType::Int, 3, 1.0, 32.0, {}, "lit levels of the toon response"},
        {"form",
         ParamType::Enum,
         "auto",
         std::nullopt,
         std::nullopt,
         {kFormNames.begin(), kFormNames.end()},
         "environment estimator: mis (samples from the environment, for glossy half from the BRDF lobe, combined by "
         "multiple importance sampling, lod-0 lookups, a control variate: unbiased), forward ((F) form, BRDF-lobe "
         "samples, filtered lookups at W(l), the filter narrowing as frames accumulate), jacobian ((J) form, "
         "environment importance sampling, lod-0 lookups, weighted by J) or auto (the material's: mis for lambert "
         "and toon, forward for glossy). The mirror ignores it; the shader is compiled per form",
         true},
        {"seed",
         ParamType::Int,
         0,
         0.0,
         2147483647.0,
         {},
         "added to the frame number that seeds the per-pixel sample scramble: renders with different seeds are "
         "independent estimates"},
        {"accumulate",
         ParamType::Bool,
         true,
         std::nullopt,
         std::nullopt,
         {},
         "progressive accumulation: while the camera, the parameters, the scene and the environment stay the same, "
         "frame k continues the sample sequence and the output is the mean of the frames since the last change "
         "(false: every frame alone, seeded by the frame number)"},
    };
}

std::vector<ParamInfo> warpParams() {
    return {
        {"strength",
         ParamType::Float,
         1.0,
         0.0,
         8.0,
         {},
         "alpha: lambda = exp(alpha tanh(c / c0)); 0 switches warping off exactly"},
        {"sensitivity",
         ParamType::Float,
         0.25,
         1e-3,
         100.0,
         {},
         "c0 > 0: the normalized curvature c = kappa max(scale, 1) at which the warp reaches 76% of its strength"},
        {"profile",
         ParamType::Enum,
         "signed",
         std::nullopt,
         std::nullopt,
         {kProfileNames.begin(), kProfileNames.end()},
         "signed (convex compresses, concave stretches) or compress (lambda >= 1 for any curvature)"},
        {"warp_weight",
         ParamType::Enum,
         "brightness",
         std::nullopt,
         std::nullopt,
         {kWarpWeightNames.begin(), kWarpWeightNames.end()},
         "weight of warped light: brightness (Phi(l') / Phi(W^-1 l'), keeps an average surface's brightness) or "
         "jacobian (J = dl/dl', the exact change of variables, which darkens point-lit images)"},
        {"warp", ParamType::Bool, true, std::nullopt, std::nullopt, {}, "apply the warp (false: exactly the Shade node)"},
        {"scale",
         ParamType::Float,
         2.0,
         0.0,
         256.0,
         {},
         "sigma in pixels normalizing the curvature, c = kappa max(sigma, 1): set it to the ShapeAnalysis scale"},
    };
}

LightingPass::EnvironmentSampling::EnvironmentSampling(const Context& context, const EnvironmentMap& environment)
    : distribution(environment.pixels()) {
    const std::vector<std::byte> bytes = environmentTableBytes(distribution);
    tables = Buffer(context,
                    {bytes.size(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryLocation::Device},
                    "environment tables (" + environment.name() + ")");
    uploadBuffer(context, tables, bytes);
}

const LightingPass::EnvironmentSampling& LightingPass::environmentSampling(const Context& context,
                                                                           const EnvironmentMap& environment) {
    auto found = environmentSampling_.find(environment.id());
    if (found == environmentSampling_.end())
        found = environmentSampling_.try_emplace(environment.id(), context, environment).first;
    return found->second;
}

const std::vector<EnvironmentPoolSample>& LightingPass::poolSamples(const EnvironmentMap& map, int blockSize,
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

const Image& LightingPass::filteredMap(const Context& context, const EnvironmentMap& environment, int exponent) {
    auto found = filteredMaps_.find({environment.id(), exponent});
    if (found == filteredMaps_.end()) {
        const ImageRGBA32F map = environmentCosinePower(environment.pixels(), exponent);
        std::vector<uint16_t> halves(map.texels.size());  // exact: the map holds half values
        std::transform(map.texels.begin(), map.texels.end(), halves.begin(), [](float v) { return glm::packHalf1x16(v); });
        Image image(context,
                    ImageDesc{map.width, map.height, VK_FORMAT_R16G16B16A16_SFLOAT,
                              VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, 1},
                    "cosine power " + std::to_string(exponent) + " (" + environment.name() + ")");
        uploadImage(context, image, asBytes(halves), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
        found = filteredMaps_.emplace(std::pair{environment.id(), exponent}, std::move(image)).first;
    }
    return found->second;
}

LightingPass::EnvironmentSplit& LightingPass::environmentSplit(const Context& context, ShaderCompiler& compiler,
                                                               const EnvironmentMap& environment) {
    EnvironmentSplit& split = environmentSplits_[environment.id()];
    if (!split.residual) {
        split.threshold = kEnvironmentThresholdFactor * environmentMeanLuminance(environment.pixels());
        split.residual = std::make_unique<EnvironmentMap>(
            context, compiler, environmentResidual(environment.pixels(), split.threshold), environment.name() + " residual");
    }
    return split;
}

EnvironmentForm environmentForm(int requested, ShadingModel material) {
    if (requested != kMaterialForm) return static_cast<EnvironmentForm>(requested);
    return material == ShadingModel::Glossy ? EnvironmentForm::Forward : EnvironmentForm::Mis;
}

int environmentLightCount(int requested, ShadingModel material) {
    if (requested != kMaterialEnvironmentLights) return requested;
    switch (material) {
        case ShadingModel::Lambert: return 32;
        case ShadingModel::Mirror: return 0;
        case ShadingModel::Glossy:
        case ShadingModel::Toon: break;
    }
    return 128;
}

const EnvironmentLights& LightingPass::environmentLights(const EnvironmentMap& environment, int count) {
    EnvironmentSplit& split = environmentSplits_.at(environment.id());
    if (split.lightCount != count) {
        split.lights = lw::environmentLights(environment.pixels(), split.threshold, count);
        split.lightCount = count;
    }
    return split.lights;
}

void LightingPass::parameterSet(const ParamInfo& param, const Node& node) {
    if (param.name == "lights") lights_ = parseLights(node.params().at("lights"), node.name());
}

bool LightingPass::changesGraph(const ParamInfo& param, const Node& node) const {
    if (param.name == "exponent") return nodeControlExponent(node) != controlExponent_;
    return param.changesGraph;
}

void LightingPass::setup(NodeSetup& setup, const Node& node, bool warping) {
    const Context& context = setup.context();
    // Made once: a rebuilt graph may be declared while frames that use them are in flight.
    if (!sampler_) sampler_ = std::make_unique<Sampler>(context, /*linear=*/false, /*repeatU=*/false, setup.scoped("sampler"));
    // The variant of this material and form (both rebuild the graph when they change).
    const int materialIndex = static_cast<int>(node.enumIndex("material"));
    // The mirror ignores the form: one variant for all.
    const int formIndex = materialIndex == int(ShadingModel::Mirror)
                              ? int(EnvironmentForm::Forward)
                              : int(environmentForm(static_cast<int>(node.enumIndex("form")), ShadingModel(materialIndex)));
    std::unique_ptr<ComputePipeline>& variant = pipelines_[{materialIndex, formIndex}];
    if (!variant)
        variant = std::make_unique<ComputePipeline>(
            context, setup.compiler(), "lighting.comp",
            ShaderDefines{{"LW_MATERIAL", std::to_string(materialIndex)}, {"LW_FORM", std::to_string(formIndex)}},
            HostBlockLayouts{lightingConstantsLayout(),
                             {{"FrameData", frameDataLayout()}, {"EnvironmentSamples", environmentSamplesLayout()}}});
    const ComputePipeline* pipeline = variant.get();

    RenderGraph& graph = setup.graph();
    const ExternalState sampled{VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    const EnvironmentMap* environment = setup.frameInputs().environment;
    if (!environment) {
        if (!fallbackSky_) fallbackSky_ = EnvironmentMap::proceduralSky(context, setup.compiler());
        environment = fallbackSky_.get();
    }
    // The tables, built whatever the form is (the background and the mirror need none, but a
    // form's variant binds them all).
    const EnvironmentSampling* sampling = &environmentSampling(context, *environment);
    const std::string environmentName = setup.scoped("environment");
    graph.importImage(environmentName, environment->image(), sampled, sampled);
    // The split's residual and its tables, used while environmentLightCount > 0 (a parameter: no rebuild).
    const EnvironmentMap& residual = *environmentSplit(context, setup.compiler(), *environment).residual;
    const EnvironmentSampling* residualSampling = &environmentSampling(context, residual);
    const std::string residualName = setup.scoped("environment_residual");
    graph.importImage(residualName, residual.image(), sampled, sampled);
    // The MIS form's control variate: the cosine-power map of both for this material and exponent
    // (an `exponent` that moves controlExponent rebuilds the graph: changesGraph). Without a
    // control variate its weight is 0 and the irradiance stands in. The other forms never read
    // them (the form rebuilds the graph too): the maps themselves stand in, and the convolution
    // (~1.7 s of CPU for glossy's m = 32 under a 1k map) is not made.
    const int controlExponent = controlExponent_ = nodeControlExponent(node);
    const bool controlVariate = formIndex == int(EnvironmentForm::Mis);
    const std::string filteredName = setup.scoped("environment_filtered");
    graph.importImage(filteredName,
                      controlVariate ? filteredMap(context, *environment, std::max(controlExponent, 1)) : environment->image(),
                      sampled, sampled);
    const std::string residualFilteredName = setup.scoped("environment_residual_filtered");
    graph.importImage(residualFilteredName,
                      controlVariate ? filteredMap(context, residual, std::max(controlExponent, 1)) : residual.image(), sampled,
                      sampled);

    // A rebuilt graph (scene, environment, extent or graph changed) restarts the accumulation.
    accumulation_.reset();
    const Extent historyExtent = graph.outputExtent();
    const Image& history = accumulation_.history(context, historyExtent.width, historyExtent.height, setup.scoped("history"));
    const ExternalState kept{VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                             VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL};
    const std::string historyIn = setup.scoped("history_in");
    const std::string historyOut = setup.scoped("history");
    graph.importImage(historyIn, history, kept, kept);

    std::string curvature = warping ? setup.input("curvature") : setup.scoped("flat_curvature");
    if (!warping) {
        if (!flatCurvature_) {
            flatCurvature_ = std::make_unique<Image>(
                context,
                ImageDesc{1, 1, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, 1},
                setup.scoped("flat curvature"));
            const std::vector<float> zero(4, 0.0f);
            uploadImage(context, *flatCurvature_, asBytes(zero), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
        }
        graph.importImage(curvature, *flatCurvature_, sampled, sampled);
    }

    const std::string normal = setup.input("normal");
    const std::string depth = setup.input("depth");
    const std::string albedo = setup.input("albedo");
    const std::string output = setup.output("color");
    graph.addPass(setup.scoped(), PassQueue::Compute, [&](PassBuilder& builder) {
        const ImageHandle normalImage = builder.readImage(normal, ResourceUse::SampledRead);
        const ImageHandle depthImage = builder.readImage(depth, ResourceUse::SampledRead);
        const ImageHandle albedoImage = builder.readImage(albedo, ResourceUse::SampledRead);
        const ImageHandle curvatureImage = builder.readImage(curvature, ResourceUse::SampledRead);
        const ImageHandle environmentImage = builder.readImage(environmentName, ResourceUse::SampledRead);
        const ImageHandle residualImage = builder.readImage(residualName, ResourceUse::SampledRead);
        const ImageHandle filteredImage = builder.readImage(filteredName, ResourceUse::SampledRead);
        const ImageHandle residualFilteredImage = builder.readImage(residualFilteredName, ResourceUse::SampledRead);
        const ImageHandle historyImage = builder.modifyImage(historyIn, historyOut, ResourceUse::StorageReadWrite);
        const ImageHandle outputImage =
            builder.createImage(output, {ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT}, ResourceUse::StorageWrite);
        return [this, &node, warping, pipeline, materialIndex, formIndex, environment, &residual, sampling, residualSampling,
                inputs = &setup.frameInputs(), normalImage, depthImage, albedoImage, curvatureImage, environmentImage,
                residualImage, filteredImage, residualFilteredImage, controlExponent, outputImage, historyImage, historyExtent,
                nodeLabel = node.label()](PassContext& ctx) {
            for (const ImageHandle input : {normalImage, depthImage, albedoImage}) ctx.requireOutputExtent(input, nodeLabel);
            if (warping) ctx.requireOutputExtent(curvatureImage, nodeLabel);  // Shade binds a 1x1 stand-in
            const Extent extent = ctx.outputExtent();
            const std::vector<WorldLight>& lights = lights_;
            const glm::mat4 view = inputs->camera.view();
            // The environment's lights belong to the environment term: none without it (env_samples 0).
            const int lightCount = environmentLightCount(node.param<int32_t>("env_lights"), ShadingModel(materialIndex));
            const bool split = lightCount > 0 && node.param<int32_t>("env_samples") > 0;
            static const EnvironmentLights none;
            const EnvironmentLights& extracted = split ? environmentLights(*environment, lightCount) : none;
            const size_t records = lights.size() + extracted.lights.size() + extracted.children.size();
            const Buffer& buffer =
                slotBuffer(ctx.context(), frameBuffers_, ctx.frameIndex(),
                           kLightsOffset + sizeof(GpuLight) * std::max<size_t>(records, 1), "lighting frame data");
            auto* bytes = static_cast<std::byte*>(buffer.mapped());
            LightingFrameHeader header;
            header.viewToWorld = glm::mat4(glm::transpose(glm::mat3(view)));
            if (warping) header.warpWeight = static_cast<int32_t>(node.enumIndex("warp_weight"));
            header.controlExponent = static_cast<float>(controlExponent);
            LightingConstants constants;
            constants.view = ViewUniforms::from(inputs->camera, extent.width, extent.height);
            // A resize without a rebuild leaves the history at its old size: no accumulation then.
            const bool accumulate = node.param<bool>("accumulate") && extent == historyExtent;
            const uint32_t seedOffset = static_cast<uint32_t>(node.param<int32_t>("seed"));
            const ProgressiveAccumulation::Frame frame =
                accumulation_.next(accumulate, accumulationKey(constants.view, view, node.params(), *inputs, environment->id()),
                                   inputs->frameNumber + seedOffset);
            header.accumulationIndex = frame.index;
            header.environmentLightBegin = static_cast<int32_t>(lights.size());
            std::memcpy(bytes, &header, sizeof header);
            // The user's lights, then the environment's (times env_intensity) and their children, in view space.
            std::byte* record = bytes + kLightsOffset;
            const auto write = [&](const GpuLight& light) {
                std::memcpy(record, &light, sizeof light);
                record += sizeof light;
            };
            for (const WorldLight& light : lights) write(toViewSpace(light, view));
            const float environmentIntensity = node.param<float>("env_intensity");
            for (const EnvironmentLight& light : extracted.lights) write(toViewSpace(light, environmentIntensity, view));
            for (const EnvironmentLight& light : extracted.children) write(toViewSpace(light, environmentIntensity, view));

            constants.lightCount = static_cast<int32_t>(lights.size() + extracted.lights.size());
            constants.environmentSamples = node.param<int32_t>("env_samples");
            constants.seed = frame.seed;
            constants.exponent = node.param<float>("exponent");
            constants.bands = node.param<int32_t>("bands");
            constants.environmentIntensity = node.param<float>("env_intensity");
            if (warping) {
                constants.warp = node.param<bool>("warp") ? 1 : 0;
                constants.alpha = node.param<float>("strength");
                constants.c0 = node.param<float>("sensitivity");
                constants.sigma = node.param<float>("scale");
                constants.profile = static_cast<int32_t>(node.enumIndex("profile"));
            }
            // The frame's environment sample pool, in view space (none for the forward form and the mirror).
            const MaterialParams material{static_cast<ShadingModel>(materialIndex), constants.exponent, constants.bands};
            const int blockSize =
                constants.environmentSamples > 0
                    ? environmentPoolBlockSize(static_cast<EnvironmentForm>(formIndex), constants.environmentSamples, material)
                    : 0;
            const size_t poolEntries = size_t(kPoolGroups) * kPoolFrames * static_cast<size_t>(blockSize);
            const Buffer& poolBuffer =
                slotBuffer(ctx.context(), poolBuffers_, ctx.frameIndex(),
                           sizeof(GpuEnvironmentSample) * std::max<size_t>(poolEntries, 1), "environment sample pool");
            if (blockSize > 0) {
                const std::vector<EnvironmentPoolSample>& pool =
                    poolSamples(split ? residual : *environment, blockSize,
                                environmentPoolScramble(seedOffset, frame.seed - seedOffset,
                                                        static_cast<uint32_t>(std::max(frame.index, 0))));
                const glm::dmat3 worldToView(glm::mat3{view});
                auto* entry = static_cast<GpuEnvironmentSample*>(poolBuffer.mapped());
                for (const EnvironmentPoolSample& sample : pool)
                    *entry++ = {glm::vec3(worldToView * sample.direction), float(sample.pdf), glm::vec3(sample.radiance), 0.0f};
            }
            const VkSampler texels = sampler_->handle();
            pipeline->dispatch(
                ctx.cmd(), ctx.descriptors(),
                {ctx.sampledImage("normals", normalImage, texels), ctx.sampledImage("depths", depthImage, texels),
                 ctx.sampledImage("albedos", albedoImage, texels), ctx.sampledImage("curvature", curvatureImage, texels),
                 ctx.sampledImage("environment", environmentImage, environment->sampler()),
                 ctx.sampledImage("residual", split ? residualImage : environmentImage, environment->sampler()),
                 ctx.sampledImage("filtered", split ? residualFilteredImage : filteredImage, environment->sampler()),
                 ctx.storageImage("color", outputImage), DescriptorResource::buffer("frameData", buffer.handle()),
                 DescriptorResource::buffer("environmentTables", (split ? residualSampling : sampling)->tables.handle()),
                 DescriptorResource::buffer("environmentSamples", poolBuffer.handle()),
                 ctx.storageImage("history", historyImage)},
                constants, extent.width, extent.height);
        };
    });
}

}  // namespace lw
