#pragma once
// What the lighting pass keeps across frames and graph rebuilds, in one cache: the shader
// variants, the sampler, a fallback sky (when FrameInputs has no environment), per
// environment its sampling tables, split and cosine-power maps, per frame slot its frame and
// pool buffers, the sample pool and the progressive accumulation's reset rule (its running
// mean is the pass's output, a graph history) and, for Shade, a 1x1 flat curvature image bound to the binding the shader
// never reads with warping off. Everything is made on first use and kept for the cache's
// lifetime: a rebuilt graph may be declared while frames that use the previous one's are in
// flight.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "lightwarp/environment_lights.hpp"
#include "lightwarp/environment_map.hpp"
#include "lightwarp/environment_sampling.hpp"
#include "lightwarp/lighting_types.hpp"
#include "lightwarp/lit_sphere.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/resources.hpp"
#include "progressive_accumulation.hpp"

namespace lw {

class Context;
class NodeSetup;
class ShaderCompiler;
struct LightingNodeSettings;

class LightingResources {
public:
    // What the sampled forms draw from a map with: its distribution (the pool's samples) and the
    // EnvironmentTables buffer (the densities).
    struct EnvironmentSampling {
        EnvironmentSampling(const Context& context, const EnvironmentMap& environment);
        EnvironmentDistribution distribution;
        Buffer tables;
    };

    // What one graph build binds besides the G-buffer and its output, all owned by the cache.
    struct Bindings {
        // The variant the pipeline is compiled for and the m of the cosine-power maps: the
        // settings' when the graph was built (a change of any rebuilds it).
        ShadingModel material = ShadingModel::Lambert;
        EnvironmentForm form = EnvironmentForm::Forward;
        bool environmentTerm = false;  // env_samples > 0
        bool scaling = false;          // scaling > 0: the curvature is read for the radiance scaling per light
        bool litSpherePair = false;    // the lit_sphere material's pair, mixed by the curvature
        int controlExponent = 0;
        const ComputePipeline* pipeline = nullptr;
        const Sampler* sampler = nullptr;  // nearest, clamped: the G-buffer
        // The frame inputs' environment or the fallback sky, and the residual of its split
        // (sampled while environmentLightCount > 0, a parameter: no rebuild), with their tables.
        const EnvironmentMap* environment = nullptr;
        const EnvironmentMap* residual = nullptr;
        const EnvironmentSampling* sampling = nullptr;
        const EnvironmentSampling* residualSampling = nullptr;
        // The MIS form's control variate: the cosine-power maps of both. The other forms never
        // read them: the maps themselves stand in, and the convolution is not made.
        const Image* filtered = nullptr;
        const Image* residualFiltered = nullptr;
        const Image* flatCurvature = nullptr;  // Shade's stand-in for the curvature; null when warping or scaling
        // The lit_sphere material's picture and its sampler; null for the other materials.
        const Image* litSphere = nullptr;
        const Image* litSphereConcave = nullptr;  // the pair's concave picture; null without the pair
        const Sampler* litSphereSampler = nullptr;
    };

    // What a build of `setup`'s graph with `settings` binds, made where missing. A rebuilt graph
    // (scene, environment, extent or graph changed) restarts the accumulation: this does.
    Bindings bind(const NodeSetup& setup, const LightingNodeSettings& settings, bool warping);

    // lighting.comp compiled for (material, form, warping, environment term, scaling, lit-sphere
    // pair) (LW_MATERIAL, LW_FORM, LW_WARP, LW_ENVIRONMENT, LW_SCALING, LW_LIT_SPHERE_PAIR):
    // Shade's variant carries no warp code, one for
    // env_samples 0 no environment term, which lavapipe would run even where it is switched off,
    // and one without radiance scaling none of its arithmetic.
    struct Variant {
        ShadingModel material = ShadingModel::Lambert;
        EnvironmentForm form = EnvironmentForm::Forward;
        bool warping = false, environmentTerm = false, scaling = false, litSpherePair = false;
        auto operator<=>(const Variant&) const = default;
    };
    const ComputePipeline& pipeline(const Context& context, ShaderCompiler& compiler, const Variant& variant);
    // The tables of `environment`, one per map (EnvironmentMap::id()).
    const EnvironmentSampling& environmentSampling(const Context& context, const EnvironmentMap& environment);
    // environmentCosinePower(exponent) of `environment` as half floats, one per map and exponent
    // (powers of 2).
    const Image& filteredMap(const Context& context, const EnvironmentMap& environment, int exponent);
    // The residual of the split of `environment` (lightwarp/environment_lights.hpp), one per map.
    const EnvironmentMap& residual(const Context& context, ShaderCompiler& compiler, const EnvironmentMap& environment);
    // The `count` lights of the split of `environment` (its residual made first): one list per
    // map, recomputed when `env_lights` changes the count, not one per value.
    const EnvironmentLights& environmentLights(const EnvironmentMap& environment, int count);
    // The pool of `blockSize` samples per block drawn from `map` (its sampling made first) with
    // `scramble`, in world space: redrawn when one of the three changes (an accumulation keeps
    // them kPoolFrames frames), else the last one.
    const std::vector<EnvironmentPoolSample>& poolSamples(const EnvironmentMap& map, int blockSize, glm::uvec2 scramble);
    // Frame slot `slot`'s host-visible buffer for the FrameData block (LightingFrameHeader and
    // the lights) and for the pool in view space (GpuEnvironmentSample), with room for `bytes`.
    // A slot is recorded only after its previous frame completed (FrameLoop waits on the slot's
    // fence; executeAndWait on the whole frame), so its buffer may be rewritten or replaced.
    const Buffer& frameBuffer(const Context& context, uint32_t slot, VkDeviceSize bytes);
    const Buffer& poolBuffer(const Context& context, uint32_t slot, VkDeviceSize bytes);
    ProgressiveAccumulation& accumulation() { return accumulation_; }

private:
    struct EnvironmentSplit {
        std::unique_ptr<EnvironmentMap> residual;
        double threshold = 0.0;
        int lightCount = -1;
        EnvironmentLights lights;
    };
    struct SamplePool {
        uint64_t mapId = 0;
        int blockSize = 0;
        glm::uvec2 scramble{0u};
        std::vector<EnvironmentPoolSample> samples;
    };
    const Image& flatCurvature(const Context& context, const std::string& name);

    std::map<Variant, std::unique_ptr<ComputePipeline>> pipelines_;
    std::unique_ptr<Sampler> sampler_;
    std::unique_ptr<EnvironmentMap> fallbackSky_;
    std::unique_ptr<Image> flatCurvature_;
    std::unordered_map<uint64_t, EnvironmentSampling> environmentSampling_;  // by EnvironmentMap::id()
    std::unordered_map<uint64_t, EnvironmentSplit> environmentSplits_;       // by the split map's id()
    std::map<std::pair<uint64_t, int>, Image> filteredMaps_;                 // by EnvironmentMap::id(), exponent
    LitSpheres litSpheres_;                                                  // the lit_sphere material's
    std::vector<Buffer> frameBuffers_;                                       // per frame slot
    std::vector<Buffer> poolBuffers_;                                        // per frame slot
    SamplePool pool_;
    ProgressiveAccumulation accumulation_;
};

}  // namespace lw
