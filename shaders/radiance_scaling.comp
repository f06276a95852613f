#version 450
#extension GL_GOOGLE_include_directive : require
// Radiance scaling (passes/radiance_scaling.hpp, docs/techniques.md): MeshLab's finest-scale
// curvature from the gradient buffer of the normals (or, with LW_ANALYSIS_CURVATURE, the mean
// curvature of a ShapeAnalysis output), cut at silhouettes, shown as scaled Lambert shading,
// as the scaled input radiance (LW_COLOR_INPUT; its exposure with LW_EXPOSURE_INPUT), through
// the lit spheres (procedural, or images with LW_SPHERE_IMAGES) or as one of the two
// descriptors. Neighbours outside the image clamp to its edge, as a clamp-to-edge texture read
// does.
#include "include/radiance_scaling.glsl"
#include "include/tone_map.glsl"

#ifndef LW_ANALYSIS_CURVATURE
#define LW_ANALYSIS_CURVATURE 0
#endif
#ifndef LW_COLOR_INPUT
#define LW_COLOR_INPUT 0
#endif
#ifndef LW_EXPOSURE_INPUT
#define LW_EXPOSURE_INPUT 0
#endif
#ifndef LW_SPHERE_IMAGES
#define LW_SPHERE_IMAGES 0
#endif

layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0) uniform sampler2D normal;  // G-buffer: xyz normal, w coverage
layout(set = 0, binding = 1) uniform sampler2D depth;
layout(set = 0, binding = 2) uniform sampler2D albedo;
#if LW_ANALYSIS_CURVATURE
layout(set = 0, binding = 3) uniform sampler2D curvature;  // kappa_u, kappa_v, u.x, u.y
#endif
layout(set = 0, binding = 4, rgba32f) uniform writeonly image2D result;
#if LW_COLOR_INPUT
layout(set = 0, binding = 5) uniform sampler2D color;  // linear radiance, alpha coverage
#endif
#if LW_EXPOSURE_INPUT
layout(set = 0, binding = 6, std430) readonly buffer Exposure {
    LwExposureRecord record;
} exposure;
#endif
#if LW_SPHERE_IMAGES
// Lit-sphere images, linear RGB, row 0 at the top (uv.y = 1), clamped at the edges.
layout(set = 0, binding = 7) uniform sampler2D convexSphere;
layout(set = 0, binding = 8) uniform sampler2D concaveSphere;
vec3 convexSphereAt(vec2 uv) { return textureLod(convexSphere, vec2(uv.x, 1.0 - uv.y), 0.0).rgb; }
vec3 concaveSphereAt(vec2 uv) { return textureLod(concaveSphere, vec2(uv.x, 1.0 - uv.y), 0.0).rgb; }
#else
vec3 convexSphereAt(vec2 uv) { return lw_radianceConvexSphere(uv); }
vec3 concaveSphereAt(vec2 uv) { return lw_radianceConcaveSphere(uv); }
#endif

// lw::RadianceDisplay (0 is lambert).
const int kDisplayColorDescriptor = 1;
const int kDisplayGreyDescriptor = 2;
const int kDisplayRadiance = 3;
const int kDisplayLitSphere = 4;

layout(push_constant) uniform Params {
    vec4 light;  // xyz: unit direction to the light (view space), w: intensity
    float enhancement;
    float analysisScale;  // sigma of the curvature input, pixels
    int display;
    uint invert;
    uint doubleSided;
    float transition;  // the lit-sphere pair's strength in place of the enhancement
    uint sphereCount;  // 1: the convex sphere alone; 2: the pair
    uint anisotropic;  // the curvature along `direction` instead of the mean (analysis source)
    vec2 direction;    // unit screen direction of the light (view plane, y up)
} params;

ivec2 clampedNeighbour(ivec2 p, ivec2 offset) {
    return clamp(p + offset, ivec2(0), textureSize(depth, 0) - 1);
}

// The mean over the 8 neighbours of their silhouette terms.
float silhouetteWeight(ivec2 p, float centreDepth) {
    float sum = 0.0;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            if (dx == 0 && dy == 0) continue;
            const float neighbourDepth = texelFetch(depth, clampedNeighbour(p, ivec2(dx, dy)), 0).r;
            sum += lw_radianceSilhouetteTerm(lw_radianceNormalizedDepthDifference(neighbourDepth, centreDepth));
        }
    return sum / 8.0;
}

vec2 gradientAt(ivec2 p, ivec2 offset) {
    return lw_radianceGradient(texelFetch(normal, clampedNeighbour(p, offset), 0).xyz);
}

// c0, before the tanh.
float unscaledCurvature(ivec2 p) {
#if LW_ANALYSIS_CURVATURE
    const vec4 kappa = texelFetch(curvature, p, 0);
    if (params.anisotropic != 0u)
        return lw_radianceDirectionalCurvatureFromAnalysis(kappa, params.direction, params.analysisScale);
    return lw_radianceCurvatureFromAnalysis(kappa.x, kappa.y, params.analysisScale);
#else
    // Rows count from the top, so "up" on the screen is -j.
    return lw_radianceCurvatureFromGradient(gradientAt(p, ivec2(1, 0)).x, gradientAt(p, ivec2(-1, 0)).x,
                                            gradientAt(p, ivec2(0, -1)).y, gradientAt(p, ivec2(0, 1)).y);
#endif
}

// The weighted, possibly inverted curvature at strength e (the enhancement or the transition).
float scalingCurvature(float c0, float strength, float weight) {
#if LW_ANALYSIS_CURVATURE
    // Contour-renormalized already: the interior weight (w = 1) only, so that both sources
    // share one range.
    weight = 1.0;
#endif
    const float c = lw_radianceWeightedCurvature(lw_radianceCurvature(c0, strength), weight);
    return params.invert != 0u ? -c : c;
}

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    const ivec2 size = imageSize(result);
    if (p.x >= size.x || p.y >= size.y) return;
    const vec4 n = texelFetch(normal, p, 0);
    const float d = texelFetch(depth, p, 0).r;
#if LW_COLOR_INPUT
    const vec4 radiance = texelFetch(color, p, 0);
#endif
    if (!(n.w > 0.5 && d > 0.0)) {
#if LW_COLOR_INPUT
        // The sky stays visible behind the scaled radiance.
        if (params.display == kDisplayRadiance) {
            imageStore(result, p, radiance);
            return;
        }
#endif
        imageStore(result, p, vec4(0.0));
        return;
    }
    const float weight = silhouetteWeight(p, d);
    const float c0 = unscaledCurvature(p);
    const float c = scalingCurvature(c0, params.enhancement, weight);
    vec4 shaded = vec4(0.0, 0.0, 0.0, 1.0);
    if (params.display == kDisplayColorDescriptor) {
        shaded.rgb = lw_radianceColorDescriptor(c);
    } else if (params.display == kDisplayGreyDescriptor) {
        shaded.rgb = vec3(lw_radianceGreyDescriptor(c, weight));
#if LW_COLOR_INPUT
    } else if (params.display == kDisplayRadiance) {
#if LW_EXPOSURE_INPUT
        const float exposureScale = exp2(exposure.record.ev);  // as the ToneMap applies it
#else
        const float exposureScale = 1.0;
#endif
        const float s = lw_radianceExposedShading(lw_luminance(radiance.rgb), exposureScale);
        shaded = vec4(radiance.rgb * lw_radianceScalingFunction(s, c), radiance.a);
#endif
    } else if (params.display == kDisplayLitSphere) {
        const vec2 uv = n.xy * 0.5 + 0.5;
        vec3 sphere = convexSphereAt(uv);
        if (params.sphereCount == 2u)
            sphere = mix(concaveSphereAt(uv), sphere,
                         lw_radianceSphereTransition(scalingCurvature(c0, params.transition, weight)));
        shaded.rgb = sphere * lw_radianceScalingFunction(length(sphere), c);
    } else {
        const float cosine = dot(n.xyz, params.light.xyz);
        const float s = params.doubleSided != 0u ? abs(cosine) : max(cosine, 0.0);
        shaded.rgb = texelFetch(albedo, p, 0).rgb * (params.light.w * s * lw_radianceScalingFunction(s, c));
    }
    imageStore(result, p, shaded);
}
