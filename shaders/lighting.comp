#version 450
#extension GL_EXT_control_flow_attributes : require
// Shade and WarpedLighting (docs/lighting.md): reflected radiance of delta lights ((J) form,
// exact per light) and of the environment ((F) form, filtered importance sampling) at every
// G-buffer pixel, warped by the curvature when warping is on. Background pixels show the
// environment seen through the pixel (alpha 0); surfaces have alpha 1.
#include "include/lighting.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0) uniform sampler2D normals;     // xyz view-space normal, w coverage
layout(set = 0, binding = 1) uniform sampler2D depths;      // linear view depth, 0 = background
layout(set = 0, binding = 2) uniform sampler2D albedos;     // rgb linear base color
layout(set = 0, binding = 3) uniform sampler2D curvature;   // kappa_u, kappa_v, u.x, u.y; read only when warping
layout(set = 0, binding = 4) uniform sampler2D environment; // lat-long, full mip chain
layout(set = 0, binding = 5, rgba32f) uniform writeonly image2D color;

// Host-written each frame (one buffer per frame in flight): lw::LightingFrameData.
layout(set = 0, binding = 6, std430) readonly buffer FrameData {
    mat4 viewToWorld;  // rotation part used
    LwLight lights[];
} frameData;

// lw::LightingConstants (passes/lighting_pass.hpp), 128 bytes.
layout(push_constant) uniform Params {
    LwView view;
    int lightCount;
    int environmentSamples;
    uint seed;
    int material;
    float exponent;
    int bands;
    float environmentIntensity;
    float alpha;
    float c0;
    float sigma;
    int profile;
    int warp;  // 0: curvature never read, lambda = (1, 1)
} params;

void main() {
    const ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, ivec2(params.view.extent)))) return;
    const mat3 viewToWorld = mat3(frameData.viewToWorld);
    const float depth = texelFetch(depths, pixel, 0).r;
    if (!(depth > 0.0)) {
        const vec3 ray = -lw_toEye(params.view, pixel, 1.0);
        imageStore(color, pixel, vec4(params.environmentIntensity * lw_environment(environment, viewToWorld, ray, 0.0), 0.0));
        return;
    }
    const bool warpOn = params.warp != 0;
    const vec4 curvatureTexel = warpOn ? texelFetch(curvature, pixel, 0) : vec4(0.0);
    const LwSurface s = lw_makeSurface(params.view, pixel, depth, texelFetch(normals, pixel, 0).xyz,
                                       texelFetch(albedos, pixel, 0).rgb, warpOn, curvatureTexel, params.sigma,
                                       params.alpha, params.c0, params.profile);
    const LwMaterial m = LwMaterial(params.material, params.exponent, params.bands);

    vec3 radiance = vec3(0.0);
    [[dont_unroll]] for (int i = 0; i < params.lightCount; ++i) {
        vec3 l;
        const vec3 irradiance = lw_lightIrradiance(frameData.lights[i], s.p, l);
        radiance += lw_warpedReflectance(s, m, l) * irradiance;
    }
    if (params.environmentSamples > 0) {
        const uvec2 scramble = lw_pixelScramble(uvec2(pixel), params.seed);
        radiance += params.environmentIntensity *
                    lw_forwardEnvironment(s, m, environment, viewToWorld, params.environmentSamples, scramble);
    }
    imageStore(color, pixel, vec4(radiance, 1.0));
}
