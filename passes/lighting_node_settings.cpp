#include "lighting_node_settings.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include "lightwarp/enhancement_target.hpp"
#include "lightwarp/environment_sampling.hpp"
#include "lightwarp/error.hpp"

namespace lw {
namespace {

constexpr std::array<const char*, 5> kMaterialNames{"lambert", "glossy", "mirror", "toon", "lit_sphere"};  // ShadingModel
constexpr std::array<const char*, 2> kProfileNames{"compress", "signed"};                                  // WarpProfile
constexpr std::array<const char*, 2> kWarpWeightNames{"brightness", "jacobian"};                           // WarpWeight
constexpr std::array<const char*, 4> kFormNames{"forward", "jacobian", "mis", "auto"};  // EnvironmentForm, then kMaterialForm
constexpr std::array<const char*, 2> kLitSpheresNames{"convex", "pair"};                // LightingNodeSettings::litSpherePair
// An enum parameter's value is its index among the choices: each name at its enum's value.
static_assert(std::string_view(kMaterialNames[int(ShadingModel::Lambert)]) == "lambert" &&
              std::string_view(kMaterialNames[int(ShadingModel::Glossy)]) == "glossy" &&
              std::string_view(kMaterialNames[int(ShadingModel::Mirror)]) == "mirror" &&
              std::string_view(kMaterialNames[int(ShadingModel::Toon)]) == "toon" &&
              std::string_view(kMaterialNames[int(ShadingModel::LitSphere)]) == "lit_sphere");
static_assert(std::string_view(kProfileNames[int(WarpProfile::Compress)]) == "compress" &&
              std::string_view(kProfileNames[int(WarpProfile::Signed)]) == "signed");
static_assert(std::string_view(kWarpWeightNames[int(WarpWeight::Brightness)]) == "brightness" &&
              std::string_view(kWarpWeightNames[int(WarpWeight::Jacobian)]) == "jacobian");
static_assert(std::string_view(kFormNames[int(EnvironmentForm::Forward)]) == "forward" &&
              std::string_view(kFormNames[int(EnvironmentForm::Jacobian)]) == "jacobian" &&
              std::string_view(kFormNames[int(EnvironmentForm::Mis)]) == "mis" &&
              std::string_view(kFormNames[kMaterialForm]) == "auto");

glm::vec3 finiteVec3(const nlohmann::json& entry, const char* key, glm::vec3 fallback, const std::string& where) {
    if (!entry.contains(key)) return fallback;
    const nlohmann::json& value = entry.at(key);
    if (!value.is_array() || value.size() != 3 || !std::all_of(value.begin(), value.end(), [](const nlohmann::json& v) {
            return v.is_number() && std::isfinite(v.get<double>());
        }))
        throw Error(where + ": '" + key + "' must be an array of 3 finite numbers");
    return {value[0].get<float>(), value[1].get<float>(), value[2].get<float>()};
}

nlohmann::json defaultLights() {
    return nlohmann::json::array({
        {{"type", "directional"}, {"direction", {-0.45, 0.7, 0.55}}, {"color", {1.0, 0.95, 0.85}}, {"intensity", 2.5}},
        {{"type", "directional"}, {"direction", {0.7, 0.1, 0.35}}, {"color", {0.75, 0.85, 1.0}}, {"intensity", 0.6}},
    });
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
         "environment samples per pixel, drawn as `form` says (forward: from the BRDF lobe; jacobian: from the map; mis: "
         "both) (0: no environment lighting; the mirror uses one)"},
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
         "(albedo / pi times the banded cosine), lit_sphere (albedo times the `lit_sphere` picture at the normal that "
         "reflects the eye to the warped mirror direction; lights and environment unused); the shader is compiled per "
         "material",
         true},
        {"lit_sphere",
         ParamType::Path,
         "",
         std::nullopt,
         std::nullopt,
         {},
         "material lit_sphere: a square lit-sphere (MatCap) image file, read at n.xy / 2 + 1/2; empty: the procedural "
         "clay sphere",
         true},
        {"lit_spheres",
         ParamType::Enum,
         "convex",
         std::nullopt,
         std::nullopt,
         {kLitSpheresNames.begin(), kLitSpheresNames.end()},
         "material lit_sphere: the `lit_sphere` picture alone, or MeshLab's pair, it on convex regions and "
         "`lit_sphere_concave` on concave ones, mixed by the `curvature` input (which must then be connected)",
         true},
        {"lit_sphere_concave",
         ParamType::Path,
         "",
         std::nullopt,
         std::nullopt,
         {},
         "lit_spheres pair: the concave regions' lit-sphere image file; empty: the procedural concave clay sphere",
         true},
        {"transition",
         ParamType::Float,
         0.5,
         0.0,
         1.0,
         {},
         "lit_spheres pair: the strength e of the curvature c_t that mixes the pair, smoothstep(0.3, 0.7, c_t / 2 + 1/2) of "
         "the convex picture (c_t as the radiance scaling's beta at enhancement e)"},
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
        {"scaling",
         ParamType::Float,
         0.0,
         0.0,
         1.0,
         {},
         "radiance scaling (I3D 2010) of every light and environment direction by the `curvature` input: its "
         "enhancement e, sigma(s, c) on each direction's shading value s with c = tanh(15 e c0 / 3.11622) / 2, c0 the "
         "mean curvature times max(scale, 1); 0: off. Turning it on or off rebuilds the graph; on, `curvature` must "
         "be connected"},
        {"scaling_invert",
         ParamType::Bool,
         false,
         std::nullopt,
         std::nullopt,
         {},
         "flip the curvature of the radiance scaling and of the lit-sphere pair's mix"},
        {"scale",
         ParamType::Float,
         2.0,
         0.0,
         256.0,
         {},
         "sigma in pixels normalizing the curvature, c = kappa max(sigma, 1), for the warp and the radiance scaling: set "
         "it to the ShapeAnalysis scale"},
        targetContrastParam(),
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
    };
}

EnvironmentForm environmentForm(int requested, ShadingModel material) {
    if (requested != kMaterialForm) return static_cast<EnvironmentForm>(requested);
    return material == ShadingModel::Glossy ? EnvironmentForm::Forward : EnvironmentForm::Mis;
}

int environmentLightCount(int requested, ShadingModel material) {
    if (requested != kMaterialEnvironmentLights) return requested;
    switch (material) {
        case ShadingModel::Lambert: return 32;
        case ShadingModel::Mirror:
        case ShadingModel::LitSphere: return 0;
        case ShadingModel::Glossy:
        case ShadingModel::Toon: break;
    }
    return 128;
}

EnvironmentForm LightingNodeSettings::variantForm() const {
    return material == ShadingModel::Mirror || material == ShadingModel::LitSphere ? EnvironmentForm::Forward
                                                                                   : environmentForm(form, material);
}

int LightingNodeSettings::controlExponent() const { return lw::controlExponent({material, exponent, 0}); }

LightingNodeSettings lightingNodeSettings(const Node& node, bool warping) {
    LightingNodeSettings settings;
    settings.lights = parseLights(node.params().at("lights"), node.name());
    settings.environmentSamples = node.param<int32_t>("env_samples");
    settings.environmentLights = node.param<int32_t>("env_lights");
    settings.environmentIntensity = node.param<float>("env_intensity");
    settings.material = static_cast<ShadingModel>(node.enumIndex("material"));
    settings.exponent = node.param<float>("exponent");
    settings.bands = node.param<int32_t>("bands");
    settings.litSphere = node.param<std::string>("lit_sphere");
    settings.litSpherePair = node.enumIndex("lit_spheres") == 1;
    settings.litSphereConcave = node.param<std::string>("lit_sphere_concave");
    settings.transition = node.param<float>("transition");
    settings.form = static_cast<int>(node.enumIndex("form"));
    settings.seedOffset = static_cast<uint32_t>(node.param<int32_t>("seed"));
    settings.accumulate = node.param<bool>("accumulate");
    settings.scale = node.param<float>("scale");
    settings.scaling = node.param<float>("scaling");
    settings.scalingInvert = node.param<bool>("scaling_invert");
    if (warping)
        settings.warp = WarpSettings{node.param<bool>("warp"), node.param<float>("strength"), node.param<float>("sensitivity"),
                                     static_cast<WarpProfile>(node.enumIndex("profile")),
                                     static_cast<WarpWeight>(node.enumIndex("warp_weight"))};
    settings.parametersText = node.params().dump();
    settings.nodeLabel = node.label();
    return settings;
}

}  // namespace lw
