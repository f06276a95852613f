#version 450
#extension GL_EXT_control_flow_attributes : require
// Shade and WarpedLighting (docs/lighting.md): reflected radiance of delta lights ((J) form,
// exact per light) and of the environment ((F) form, filtered importance sampling; with
// form = jacobian the (J) form, environment importance sampling) at every G-buffer pixel,
// warped by the curvature when warping is on. Background pixels show the environment seen
// through the pixel (alpha 0); surfaces have alpha 1.
#include "include/lighting.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0) uniform sampler2D normals;     // xyz view-space normal, w coverage
layout(set = 0, binding = 1) uniform sampler2D depths;      // linear view depth, 0 = background
layout(set = 0, binding = 2) uniform sampler2D albedos;     // rgb linear base color
layout(set = 0, binding = 3) uniform sampler2D curvature;   // kappa_u, kappa_v, u.x, u.y; read only when warping
layout(set = 0, binding = 4) uniform sampler2D environment; // lat-long, full mip chain
layout(set = 0, binding = 5, rgba32f) uniform writeonly image2D color;

// Host-written each frame (one buffer per frame in flight): lw::LightingFrameHeader, then
// the lights (lw::GpuLight).
layout(set = 0, binding = 6, std430) readonly buffer FrameData {
    mat4 viewToWorld;     // rotation part used
    int environmentForm;  // lw::EnvironmentForm: 0 forward, 1 jacobian
    LwLight lights[];     // at byte 80
} frameData;

// The importance-sampling tables of the environment's level 0 (lw::EnvironmentDistribution,
// as floats), built once per EnvironmentMap: the marginal CDF over rows (height + 1 entries),
// then one conditional CDF per row (width + 1 entries each).
layout(set = 0, binding = 7, std430) readonly buffer EnvironmentTables {
    uint width;
    uint height;
    float cdf[];
} environmentTables;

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

// Continuous inversion of the CDF of n pieces at cdf[offset .. offset + n] (cdf[offset] = 0,
// cdf[offset + n] = 1), as lighting_reference.cpp's invertCdf: std::upper_bound, the piece
// before it, the position in [0, n) and the density of the piece.
float lw_invertCdf(uint offset, uint n, float xi, out float density) {
    uint first = 0u;
    uint count = n + 1u;
    [[dont_unroll]] while (count > 0u) {
        const uint step = count / 2u;
        if (!(xi < environmentTables.cdf[offset + first + step])) {
            first += step + 1u;
            count -= step + 1u;
        } else {
            count = step;
        }
    }
    const uint piece = min(uint(max(int(first) - 1, 0)), n - 1u);
    const float lower = environmentTables.cdf[offset + piece];
    const float mass = environmentTables.cdf[offset + piece + 1u] - lower;
    const float within = mass > 0.0 ? clamp((xi - lower) / mass, 0.0, 1.0) : 0.5;
    density = mass * float(n);
    return float(piece) + within;
}

// The (J) form, L' = Integral rho(e, W^-1(l')) <n . W^-1(l')> L_i(l') J(l') dl', with `count`
// directions l' drawn from the environment tables (point i = lw_samplePoint(i, scramble)),
// L_i at lod 0: lighting_reference.cpp's jacobianEnvironment.
vec3 lw_jacobianEnvironment(LwSurface s, LwMaterial m, sampler2D environment, mat3 viewToWorld, int count,
                            uvec2 scramble) {
    const uint width = environmentTables.width;
    const uint height = environmentTables.height;
    const mat3 worldToView = transpose(viewToWorld);
    vec3 sum = vec3(0.0);
    [[dont_unroll]] for (int i = 0; i < count; ++i) {
        const vec2 xi = lw_samplePoint(uint(i), scramble);
        float rowDensity;
        float columnDensity;
        const float y = lw_invertCdf(0u, height, xi.y, rowDensity);
        const uint row = min(uint(y), height - 1u);
        const float x = lw_invertCdf(height + 1u + row * (width + 1u), width, xi.x, columnDensity);
        const vec2 uv = vec2(x / float(width), y / float(height));
        const float pdf = rowDensity * columnDensity / lw_latLongJacobian(uv.y);
        if (!(pdf > 0.0) || isinf(pdf)) continue;  // a pole: no solid angle
        const vec3 l = worldToView * lw_latLongDirection(uv);
        sum += lw_warpedReflectance(s, m, l) * textureLod(environment, uv, 0.0).rgb / pdf;
    }
    return sum / float(count);
}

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
        if (frameData.environmentForm == 1 && m.kind != LW_MATERIAL_MIRROR) {
            radiance += params.environmentIntensity *
                        lw_jacobianEnvironment(s, m, environment, viewToWorld, params.environmentSamples, scramble);
        } else {
            radiance += params.environmentIntensity *
                        lw_forwardEnvironment(s, m, environment, viewToWorld, params.environmentSamples, scramble);
        }
    }
    imageStore(color, pixel, vec4(radiance, 1.0));
}
