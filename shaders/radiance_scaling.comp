#version 450
#extension GL_GOOGLE_include_directive : require
// Radiance scaling (passes/radiance_scaling.hpp, docs/techniques.md): MeshLab's finest-scale
// curvature from the gradient buffer of the normals (or, with LW_ANALYSIS_CURVATURE, the mean
// curvature of a ShapeAnalysis output), cut at silhouettes, shown as scaled Lambert shading or
// as one of the two descriptors. Neighbours outside the image clamp to its edge, as a
// clamp-to-edge texture read does.
#include "include/radiance_scaling.glsl"

#ifndef LW_ANALYSIS_CURVATURE
#define LW_ANALYSIS_CURVATURE 0
#endif

layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0) uniform sampler2D normal;  // G-buffer: xyz normal, w coverage
layout(set = 0, binding = 1) uniform sampler2D depth;
layout(set = 0, binding = 2) uniform sampler2D albedo;
#if LW_ANALYSIS_CURVATURE
layout(set = 0, binding = 3) uniform sampler2D curvature;  // kappa_u, kappa_v, u.x, u.y
#endif
layout(set = 0, binding = 4, rgba32f) uniform writeonly image2D result;

// lw::RadianceDisplay (0 is lambert).
const int kDisplayColorDescriptor = 1;
const int kDisplayGreyDescriptor = 2;

layout(push_constant) uniform Params {
    vec4 light;  // xyz: unit direction to the light (view space), w: intensity
    float enhancement;
    float analysisScale;  // sigma of the curvature input, pixels
    int display;
    uint invert;
    uint doubleSided;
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

float scalingCurvature(ivec2 p, float weight) {
#if LW_ANALYSIS_CURVATURE
    // Contour-renormalized already: the interior weight (w = 1) only, so that both sources
    // share one range.
    const vec4 kappa = texelFetch(curvature, p, 0);
    const float c0 = lw_radianceCurvatureFromAnalysis(kappa.x, kappa.y, params.analysisScale);
    return lw_radianceWeightedCurvature(lw_radianceCurvature(c0, params.enhancement), 1.0);
#else
    // Rows count from the top, so "up" on the screen is -j.
    const float c0 = lw_radianceCurvatureFromGradient(gradientAt(p, ivec2(1, 0)).x, gradientAt(p, ivec2(-1, 0)).x,
                                                      gradientAt(p, ivec2(0, -1)).y, gradientAt(p, ivec2(0, 1)).y);
    return lw_radianceWeightedCurvature(lw_radianceCurvature(c0, params.enhancement), weight);
#endif
}

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    const ivec2 size = imageSize(result);
    if (p.x >= size.x || p.y >= size.y) return;
    const vec4 n = texelFetch(normal, p, 0);
    const float d = texelFetch(depth, p, 0).r;
    if (!(n.w > 0.5 && d > 0.0)) {
        imageStore(result, p, vec4(0.0));
        return;
    }
    const float weight = silhouetteWeight(p, d);
    float c = scalingCurvature(p, weight);
    if (params.invert != 0u) c = -c;
    vec3 color;
    if (params.display == kDisplayColorDescriptor) {
        color = lw_radianceColorDescriptor(c);
    } else if (params.display == kDisplayGreyDescriptor) {
        color = vec3(lw_radianceGreyDescriptor(c, weight));
    } else {
        const float cosine = dot(n.xyz, params.light.xyz);
        const float s = params.doubleSided != 0u ? abs(cosine) : max(cosine, 0.0);
        color = texelFetch(albedo, p, 0).rgb * (params.light.w * s * lw_radianceScalingFunction(s, c));
    }
    imageStore(result, p, vec4(color, 1.0));
}
