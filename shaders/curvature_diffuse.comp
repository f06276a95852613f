#version 450
#extension GL_GOOGLE_include_directive : require
// One edge-aware diffusion pass of the screen-plane normal s (docs/shape_analysis.md):
// the 3x3 binomial kernel, weights of neighbours not connected to the centre zeroed and
// the rest renormalized. Variance grows by 0.5 px^2 per axis per pass.
#include "include/curvature.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// The G-buffer normal on the first pass, the previous pass's output after: xy = s, w = coverage.
layout(set = 0, binding = 0) uniform sampler2D sourceNormal;
layout(set = 0, binding = 1) uniform sampler2D depth;
// (s.x, s.y, 0, coverage); fp32 so that k passes do not accumulate k roundings.
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D smoothedNormal;

layout(push_constant) uniform Params {
    float depthThreshold;
} params;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    const ivec2 size = imageSize(smoothedNormal);
    if (!insideImage(p, size)) return;
    vec2 centreS;
    float centreDepth;
    if (!surfaceSample(sourceNormal, depth, p, centreS, centreDepth)) {
        imageStore(smoothedNormal, p, vec4(0.0));
        return;
    }
    const float binomial[3] = float[3](1.0, 2.0, 1.0);
    vec2 sum = vec2(0.0);
    float weightSum = 0.0;
    for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
            vec2 s;
            if (!connectedSample(sourceNormal, depth, p + ivec2(di, dj), centreDepth, params.depthThreshold, s)) continue;
            const float weight = binomial[di + 1] * binomial[dj + 1];
            sum += weight * s;
            weightSum += weight;
        }
    }
    imageStore(smoothedNormal, p, vec4(sum / weightSum, 0.0, 1.0));
}
