#pragma once
// The enums, GPU structs and constants of the lighting estimator (docs/lighting.md) that the
// host shares with shaders/lighting.comp and shaders/include/lighting.glsl. The values come
// from shared_constants.h, which the shaders include too.
#include <array>
#include <cstdint>

#include <glm/glm.hpp>

#include "lightwarp/host_layout.hpp"
#include "shared_constants.h"

namespace lw {

enum class ShadingModel : int32_t {
    Lambert = LW_MATERIAL_LAMBERT,
    Glossy = LW_MATERIAL_GLOSSY,
    Mirror = LW_MATERIAL_MIRROR,
    Toon = LW_MATERIAL_TOON,
    LitSphere = LW_MATERIAL_LIT_SPHERE,
};
enum class LightType : int32_t { Directional = LW_LIGHT_DIRECTIONAL, Point = LW_LIGHT_POINT };

// The `form` parameter: how the environment term is estimated (the mirror ignores it).
enum class EnvironmentForm : int32_t { Forward = LW_FORM_FORWARD, Jacobian = LW_FORM_JACOBIAN, Mis = LW_FORM_MIS };

// std430 twin of LwLight (lighting.glsl), view space: `vector` is the unit direction toward a
// directional light or a point light's position; `radiance` is the irradiance at normal
// incidence (directional) or the intensity, divided by the squared distance (point); `spread`
// the mean squared angular distance of the source's directions from `vector` (an environment
// light's cluster, EnvironmentLight::spread; 0 for a point or directional light), which widens
// the glossy lobe that weighs it (reference::widenedExponent).
struct GpuLight {
    glm::vec3 vector{0.0f, 0.0f, 1.0f};
    LightType type = LightType::Directional;
    glm::vec3 radiance{0.0f};
    float spread = 0.0f;
};
inline const HostLayout& gpuLightLayout() {
    static const HostLayout layout = LW_HOST_LAYOUT(GpuLight, vector, type, radiance, spread);
    return layout;
}

// std430 twin of LwEnvironmentSample (lighting.comp): one entry of the frame's environment
// sample pool (EnvironmentPoolSample) in view space; pdf 0: no sample.
struct GpuEnvironmentSample {
    glm::vec3 direction{0.0f, 0.0f, 1.0f};
    float pdf = 0.0f;
    glm::vec3 radiance{0.0f};
    float padding = 0.0f;
};
inline const HostLayout& gpuEnvironmentSampleLayout() {
    static const HostLayout layout = LW_HOST_LAYOUT(GpuEnvironmentSample, direction, pdf, radiance, padding);
    return layout;
}

struct MaterialParams {
    ShadingModel kind = ShadingModel::Lambert;
    double exponent = 32.0;  // glossy
    int bands = 3;           // toon
};

// The MIS form's control variate (reference::controlVariate, lw_controlVariate): its weight
// shrinks as exp(-falloff (|ln lu| + |ln lv|)) with the warp, steeper for the narrower Phong
// lobe (chosen by measurement, docs/lighting.md); glossy's lobe is kControlTaps round lobes
// weighted kControlTapWeights.
constexpr double kCosineControlFalloff = LW_COSINE_CONTROL_FALLOFF;
constexpr double kGlossyControlFalloff = LW_GLOSSY_CONTROL_FALLOFF;
constexpr int kControlTaps = LW_CONTROL_TAPS;
constexpr std::array<double, kControlTaps> kControlTapWeights{LW_CONTROL_TAP_WEIGHT_LIST};

// A light whose widened glossy lobe reaches it with a share above this of its peak is weighed
// as its children (docs/lighting.md, "Refined lights"): 0.01 is about as accurate as far smaller
// thresholds at about half their extra cost; selecting by the widened light's own value instead
// skews the mean.
constexpr double kLightRefineShare = LW_REFINE_SHARE;

}  // namespace lw
