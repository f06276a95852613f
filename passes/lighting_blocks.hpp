#pragma once
// The std430 twins of shaders/lighting.comp's blocks, checked against the shader when a
// pipeline is made (HostBlockLayouts): its push constants, the FrameData buffer the pass
// writes each frame and the EnvironmentSamples pool.
#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/host_layout.hpp"
#include "lightwarp/lighting_types.hpp"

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
    // The output's first pixel in the image (ImageWindow::origin; 0 but in a tile of a still):
    // the view and the sampling pattern follow the image's pixel.
    glm::ivec2 pixelOrigin{0};
    float scalingEnhancement = 0.0f;   // `scaling`: the radiance scaling per light's e (its variant only)
    int32_t scalingInvert = 0;         // `scaling_invert`
    float litSphereTransition = 0.0f;  // `transition`: the lit-sphere pair's mixing strength (its variant only)
    // The lights are an array of 16-byte-aligned structs (std430).
    float padding0 = 0.0f, padding1 = 0.0f, padding2 = 0.0f;
};
// The FrameData block: the header, then the lights from sizeof(LightingFrameHeader) on.
inline const HostLayout& frameDataLayout() {
    static const HostLayout layout =
        LW_HOST_LAYOUT(LightingFrameHeader, viewToWorld, controlExponent, warpWeight, accumulationIndex, environmentLightBegin,
                       pixelOrigin, scalingEnhancement, scalingInvert, litSphereTransition, padding0, padding1, padding2)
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

}  // namespace lw
