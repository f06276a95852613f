#version 450
#extension GL_GOOGLE_include_directive : require
// One edge-aware diffusion pass of the curvature tensor (docs/shape_analysis.md): the 3x3
// binomial kernel over the full tensors connected to the centre, renormalized, so a
// constant tensor stays exact up to every contour. Variance grows by 0.5 px^2 per axis
// per pass. The last pass writes the curvature.
#include "include/curvature.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// The finite-difference tensor on the first pass, the previous pass's output after.
layout(set = 0, binding = 0) uniform sampler2D sourceTensor;
// (xx, xy, yy, signed depth), fp32 so that k passes do not accumulate k roundings; with
// LW_CURVATURE_RESULT (the last pass) the node's output, (kappa_u, kappa_v, u.x, u.y) in rgba16f.
#ifdef LW_CURVATURE_RESULT
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2D result;
#else
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D result;
#endif

layout(push_constant) uniform Params {
    float depthThreshold;
} params;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    const ivec2 size = imageSize(result);
    if (!insideImage(p, size)) return;
    vec4 centre = texelFetch(sourceTensor, p, 0);
    if (centre.w != 0.0) {
        const float centreDepth = abs(centre.w);
        const float binomial[3] = float[3](1.0, 2.0, 1.0);
        vec3 sum = vec3(0.0);
        float weightSum = 0.0;
        for (int dj = -1; dj <= 1; ++dj) {
            for (int di = -1; di <= 1; ++di) {
                const ivec2 q = p + ivec2(di, dj);
                if (!insideImage(q, size)) continue;
                const vec4 texel = texelFetch(sourceTensor, q, 0);
                if (!connectedFullTensor(texel, centreDepth, params.depthThreshold)) continue;
                const float weight = binomial[di + 1] * binomial[dj + 1];
                sum += weight * texel.xyz;
                weightSum += weight;
            }
        }
        // A full centre always counts itself; a partial one without full neighbour stays as it is.
        if (weightSum > 0.0) centre = vec4(sum / weightSum, centreDepth);
    }
#ifdef LW_CURVATURE_RESULT
    imageStore(result, p, curvatureOf(centre));
#else
    imageStore(result, p, centre);
#endif
}
