#pragma once
// The one lighting pass behind the Shade and WarpedLighting nodes (docs/lighting.md):
// shaders/lighting.comp over the G-buffer, with the curvature-driven warp on or off. Both
// nodes own a LightingPass and forward their setup to it; Shade is WarpedLighting with
// warping off, so both run the same shader and the same code path.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "lightwarp/environment_lights.hpp"
#include "lightwarp/environment_map.hpp"
#include "lightwarp/environment_sampling.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/host_layout.hpp"
#include "lightwarp/lighting_types.hpp"
#include "lightwarp/node.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/resources.hpp"
#include "progressive_accumulation.hpp"

namespace lw {

// std430 twin of the push-constant block of shaders/lighting.comp.
struct LightingConstants {
    ViewUniforms view;
    int32_t lightCount = 0;
    int32_t environmentSamples = 0;
    uint32_t seed = 0;
    float exponent = 32.0f;
    int32_t bands = 3;
    float environmentIntensity = 1.0f;
    float alpha = 0.0f;
    float c0 = 0.25f;
    float sigma = 2.0f;
    int32_t profile = 0;
    int32_t warp = 0;
};
inline const HostLayout& lightingConstantsLayout() {
    static const HostLayout layout = LW_HOST_LAYOUT(LightingConstants, lightCount, environmentSamples, seed, exponent, bands,
                                                    environmentIntensity, alpha, c0, sigma, profile, warp)
                                         .nest("view", offsetof(LightingConstants, view), viewUniformsLayout());
    return layout;
}

// std430 twin of the head of lighting.comp's FrameData buffer; the lights (GpuLight) follow.
struct LightingFrameHeader {
    glm::mat4 viewToWorld{1.0f};
    float controlExponent = 0.0f;    // lw::controlExponent of the material, the map bound as `filtered`
    int32_t warpWeight = 0;          // WarpWeight
    int32_t accumulationIndex = -1;  // ProgressiveAccumulation::Frame::index
    // lights[environmentLightBegin .. lightCount - 1] are the environment's, their children
    // (EnvironmentLights::children) after them: child j of light i at lightCount + k (i - begin) + j.
    int32_t environmentLightBegin = 0;
};
// The FrameData block: the header, then the lights from sizeof(LightingFrameHeader) on.
inline const HostLayout& frameDataLayout() {
    static const HostLayout layout =
        LW_HOST_LAYOUT(LightingFrameHeader, viewToWorld, controlExponent, warpWeight, accumulationIndex, environmentLightBegin)
            .runtimeArray("lights", sizeof(LightingFrameHeader), gpuLightLayout());
    return layout;
}

// The EnvironmentSamples block: the frame's pool (GpuEnvironmentSample), kPoolGroups x
// kPoolFrames blocks of environmentPoolBlockSize entries.
inline const HostLayout& environmentSamplesLayout() {
    static const HostLayout layout =
        HostLayout{"EnvironmentSamples", 0, {}}.runtimeArray("samples", 0, gpuEnvironmentSampleLayout());
    return layout;
}

// A light of the `lights` parameter, in world space.
struct WorldLight {
    LightType type = LightType::Directional;
    glm::vec3 vector{0.0f, 0.0f, 1.0f};  // unit direction toward the light, or position
    glm::vec3 color{1.0f};
    float intensity = 1.0f;
};

constexpr uint32_t kMaxLights = 256;
constexpr int kMaxEnvironmentLights = 4096;     // the `env_lights` parameter (references use the most)
constexpr int kMaterialEnvironmentLights = -1;  // `env_lights`' default: environmentLightCount picks the count

// The environment lights a node with `env_lights = requested` evaluates for `material`: the
// requested count, or for kMaterialEnvironmentLights as many as the material's lobe needs. A
// light stands for its cluster within M/2 x power x spread (environment_lights.hpp), M the
// curvature of the lobe that weighs it: about 1 for Lambert's cosine, about n for a Phong lobe
// of exponent n, unbounded at the toon's band edges. Lambert: 32; glossy and toon: 128
// (docs/lighting.md, "A lower threshold"); the mirror: 0 (its one direction weighs no light).
int environmentLightCount(int requested, ShadingModel material);

// `form`'s "auto" (after the EnvironmentForm values), its default.
constexpr int kMaterialForm = 3;
// The estimator a node with `form` index `requested` uses for `material`: the requested one, or
// for kMaterialForm the material's (docs/lighting.md, "The glossy estimator"): mis for Lambert
// and toon, whose control variate (the unwarped cosine lobe) cancels most of the residual;
// forward for glossy, where the warped lobe's weight P / J varies across the lobe, which
// the environment samples and the control variate follow worse than the lobe's own samples,
// and its filtered lookups smooth the residual.
EnvironmentForm environmentForm(int requested, ShadingModel material);

// Parses the `lights` parameter; throws lw::Error naming the node, the parameter and the entry.
std::vector<WorldLight> parseLights(const nlohmann::json& lights, const std::string& node);
// The light in the view space of `view` (the camera's world-to-view matrix).
GpuLight toViewSpace(const WorldLight& light, const glm::mat4& view);
// An environment light as the pass appends it: directional, times `intensity` (env_intensity),
// with its cluster's spread.
GpuLight toViewSpace(const EnvironmentLight& light, float intensity, const glm::mat4& view);
// Parameters both nodes share: lights, env_samples, env_lights, env_intensity, material, exponent, bands, form, seed,
// accumulate.
std::vector<ParamInfo> shadingParams();
// The WarpedLighting parameters: strength, sensitivity, profile, warp, scale.
std::vector<ParamInfo> warpParams();

// Owns what the pass needs across graph rebuilds: the pipelines, one light buffer per frame in
// flight, the environment sampling tables, a fallback sky (when FrameInputs has no environment),
// the progressive accumulation (its history images and reset rule) and, for Shade, a 1x1 flat
// curvature image bound to the binding the shader never reads with warping off.
class LightingPass {
public:
    // Declares the pass reading setup.input("normal" | "depth" | "albedo"), and
    // setup.input("curvature") when `warping`, and writing setup.output("color"). Every
    // parameter of `node` is read when the pass records, so changes need no recompile.
    void setup(NodeSetup& setup, const Node& node, bool warping);
    // The owning node's Node::parameterSet: parses `lights` once, when it is set.
    void parameterSet(const ParamInfo& param, const Node& node);
    // The owning node's Node::changesGraph: also `exponent`, when it moves the control variate to
    // another map (controlExponent) than the graph was set up with.
    bool changesGraph(const ParamInfo& param, const Node& node) const;

private:
    // What the sampled forms draw from a map with: its distribution (the pool's samples) and the
    // EnvironmentTables buffer (the densities), built and uploaded on first use. Kept for the
    // pass's lifetime (a frame in flight may still read it).
    struct EnvironmentSampling {
        EnvironmentSampling(const Context& context, const EnvironmentMap& environment);
        EnvironmentDistribution distribution;
        Buffer tables;
    };
    // The pool of the last frame that had one (world space), kept while the map, the block
    // size and the pool's scramble stay (an accumulation's kPoolFrames frames).
    struct SamplePool {
        uint64_t mapId = 0;
        int blockSize = 0;
        glm::uvec2 scramble{0u};
        std::vector<EnvironmentPoolSample> samples;
    };
    const EnvironmentSampling& environmentSampling(const Context& context, const EnvironmentMap& environment);
    const std::vector<EnvironmentPoolSample>& poolSamples(const EnvironmentMap& map, int blockSize, glm::uvec2 scramble);
    // The split of `environment` (lightwarp/environment_lights.hpp): its residual map, made on
    // first use and kept for the pass's lifetime like the tables, and its lights for the last
    // count asked (recomputed when `env_lights` changes, so one list is kept, not one per value).
    struct EnvironmentSplit {
        std::unique_ptr<EnvironmentMap> residual;
        double threshold = 0.0;
        int lightCount = -1;
        EnvironmentLights lights;
    };
    // environmentCosinePower(exponent) of `environment` (half floats), made and uploaded on first use
    // and kept for the pass's lifetime like the tables (one per exponent used: powers of 2).
    const Image& filteredMap(const Context& context, const EnvironmentMap& environment, int exponent);
    EnvironmentSplit& environmentSplit(const Context& context, ShaderCompiler& compiler, const EnvironmentMap& environment);
    // The `count` lights of the split of `environment` (made in setup).
    const EnvironmentLights& environmentLights(const EnvironmentMap& environment, int count);

    std::vector<WorldLight> lights_;  // the `lights` parameter, parsed when set
    int controlExponent_ = -1;        // controlExponent of the last setup (-1: none yet)
    // lighting.comp compiled per (material, form) (LW_MATERIAL, LW_FORM), each made on first use
    // and kept: a rebuilt graph may be declared while frames that use another are in flight.
    std::map<std::pair<int, int>, std::unique_ptr<ComputePipeline>> pipelines_;
    std::unique_ptr<Sampler> sampler_;
    std::unique_ptr<EnvironmentMap> fallbackSky_;
    std::unique_ptr<Image> flatCurvature_;
    ProgressiveAccumulation accumulation_;
    std::vector<Buffer> frameBuffers_;  // per frame slot: LightingFrameHeader and the lights
    std::vector<Buffer> poolBuffers_;   // per frame slot: the pool in view space (GpuEnvironmentSample)
    SamplePool pool_;
    std::unordered_map<uint64_t, EnvironmentSampling> environmentSampling_;  // by EnvironmentMap::id()
    std::unordered_map<uint64_t, EnvironmentSplit> environmentSplits_;       // by the split map's id()
    std::map<std::pair<uint64_t, int>, Image> filteredMaps_;                 // by EnvironmentMap::id(), exponent
};

}  // namespace lw
