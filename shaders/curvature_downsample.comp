#version 450
#extension GL_GOOGLE_include_directive : require
// One pyramid level from the next finer one (docs/shape_analysis.md): the parent of each
// 2x2 block takes the depth of its front-most covered child and averages the children of
// the 4x4 window around it connected to that depth, [1 3 3 1] / 8 weights per axis.
#include "include/curvature.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// The G-buffer at level 0, the previous level after: xy = s, w = coverage.
layout(set = 0, binding = 0) uniform sampler2D fineNormal;
layout(set = 0, binding = 1) uniform sampler2D fineDepth;
// ceil(fine / 2): (s.x, s.y, 0, coverage) and the depth, 0 where uncovered.
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D coarseNormal;
layout(set = 0, binding = 3, r32f) uniform writeonly image2D coarseDepth;

layout(push_constant) uniform Params {
    float depthThreshold;
} params;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (!insideImage(p, imageSize(coarseNormal))) return;
    const ivec2 fineSize = textureSize(fineNormal, 0);
    float front = 0.0;
    for (int b = 0; b < 2; ++b) {
        for (int a = 0; a < 2; ++a) {
            const ivec2 child = 2 * p + ivec2(a, b);
            vec2 s;
            float depth;
            if (insideImage(child, fineSize) && surfaceSample(fineNormal, fineDepth, child, s, depth) &&
                (front == 0.0 || depth < front))
                front = depth;
        }
    }
    if (front == 0.0) {
        imageStore(coarseNormal, p, vec4(0.0));
        imageStore(coarseDepth, p, vec4(0.0));
        return;
    }
    const float tent[4] = float[4](1.0, 3.0, 3.0, 1.0);
    vec2 sSum = vec2(0.0);
    float depthSum = 0.0;
    float weightSum = 0.0;
    for (int b = 0; b < 4; ++b) {
        for (int a = 0; a < 4; ++a) {
            const ivec2 child = 2 * p - 1 + ivec2(a, b);
            vec2 s;
            float depth;
            if (!insideImage(child, fineSize) || !surfaceSample(fineNormal, fineDepth, child, s, depth) ||
                !depthsConnected(depth, front, params.depthThreshold))
                continue;
            const float weight = tent[a] * tent[b];
            sSum += weight * s;
            depthSum += weight * depth;
            weightSum += weight;
        }
    }
    imageStore(coarseNormal, p, vec4(sSum / weightSum, 0.0, 1.0));
    imageStore(coarseDepth, p, vec4(depthSum / weightSum));
}
