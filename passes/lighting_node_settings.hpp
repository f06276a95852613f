#pragma once
// The parameters of the Shade and WarpedLighting nodes (shadingParams, warpParams) and their
// typed form, LightingNodeSettings: parsed once per change (the node's parameterSet), so that
// the lighting pass records without reading a parameter by name.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "lightwarp/lighting_types.hpp"
#include "lightwarp/node.hpp"
#include "lightwarp/warp.hpp"

namespace lw {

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
// Parameters both nodes share: lights, env_samples, env_lights, env_intensity, material, lit_sphere, exponent, bands,
// form, seed, accumulate, lit_spheres, lit_sphere_concave, transition, scaling, scaling_invert, scale, target_contrast.
std::vector<ParamInfo> shadingParams();
// The WarpedLighting parameters: strength, sensitivity, profile, warp_weight, warp.
std::vector<ParamInfo> warpParams();

// warpParams, typed.
struct WarpSettings {
    bool enabled = false;      // `warp`
    float strength = 0.0f;     // `strength`: alpha
    float sensitivity = 0.0f;  // `sensitivity`: c0
    WarpProfile profile = WarpProfile::Signed;
    WarpWeight weight = WarpWeight::Brightness;  // `warp_weight`
};

// A lighting node's parameters, typed (the members' initial values are no defaults: those are
// shadingParams' and warpParams'). Floats are read as float, as the shader takes them.
struct LightingNodeSettings {
    std::vector<WorldLight> lights;
    int32_t environmentSamples = 0;     // `env_samples`
    int32_t environmentLights = 0;      // `env_lights` as set (kMaterialEnvironmentLights: the material's)
    float environmentIntensity = 0.0f;  // `env_intensity`
    ShadingModel material = ShadingModel::Lambert;
    float exponent = 0.0f;
    int32_t bands = 0;
    std::string litSphere;         // `lit_sphere`: the lit_sphere material's picture (empty: procedural)
    bool litSpherePair = false;    // `lit_spheres` = pair: litSphere on convex regions, litSphereConcave on concave ones
    std::string litSphereConcave;  // `lit_sphere_concave` (empty: procedural)
    float transition = 0.0f;       // `transition`: the pair's mixing strength
    int form = kMaterialForm;      // `form`'s index: an EnvironmentForm or kMaterialForm
    uint32_t seedOffset = 0;       // `seed`
    bool accumulate = false;
    float scale = 0.0f;                // `scale`: sigma of the curvature input, pixels
    float scaling = 0.0f;              // `scaling`: the radiance scaling per light's enhancement (0: off)
    bool scalingInvert = false;        // `scaling_invert`
    std::optional<WarpSettings> warp;  // WarpedLighting's; none for Shade
    // Every parameter as JSON text: what the accumulation's key holds of them.
    std::string parametersText;
    std::string nodeLabel;  // "node 'name' (Type)", for the errors of a lit_sphere file

    // The estimator of the shader variant: `form` resolved for the material (environmentForm),
    // the forward form for the mirror and the lit sphere, which ignore it (one variant for all).
    EnvironmentForm variantForm() const;
    // controlExponent of the material and exponent: which cosine-power map the MIS form binds.
    int controlExponent() const;
};

// The settings of `node`, a Shade (without `warping`) or a WarpedLighting. Throws lw::Error
// naming the node and the parameter for an invalid `lights` or a missing or mistyped parameter.
LightingNodeSettings lightingNodeSettings(const Node& node, bool warping);

}  // namespace lw
