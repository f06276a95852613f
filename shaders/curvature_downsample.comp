#version 450
#extension GL_GOOGLE_include_directive : require
// One pyramid level of tensors from the next finer one (docs/shape_analysis.md): the
// parent of each 2x2 block takes the depth of its front-most full child and averages the
// full tensors of the 4x4 window around it connected to that depth, [1 3 3 1] / 8 weights
// per axis, renormalized: a constant tensor stays exact up to every contour.
#include "include/curvature.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// The full-resolution tensor at level 1, the previous level after: (xx, xy, yy, signed depth).
layout(set = 0, binding = 0) uniform sampler2D fineTensor;
// ceil(fine / 2): (xx, xy, yy, depth), full tensors only, 0 where none.
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D coarseTensor;

layout(push_constant) uniform Params {
    float depthThreshold;
} params;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (!insideImage(p, imageSize(coarseTensor))) return;
    const ivec2 fineSize = textureSize(fineTensor, 0);
    // children[b][a] = child (2p - 1 + (a, b)); the 2x2 block is a, b in {1, 2}. Outside
    // the image reads as no tensor.
    vec4 children[4][4];
    float front = 0.0;
    for (int b = 0; b < 4; ++b) {
        for (int a = 0; a < 4; ++a) {
            const ivec2 child = 2 * p - 1 + ivec2(a, b);
            children[b][a] = insideImage(child, fineSize) ? texelFetch(fineTensor, child, 0) : vec4(0.0);
            const float depth = children[b][a].w;
            if (a >= 1 && a <= 2 && b >= 1 && b <= 2 && depth > 0.0 && (front == 0.0 || depth < front)) front = depth;
        }
    }
    if (front == 0.0) {
        imageStore(coarseTensor, p, vec4(0.0));
        return;
    }
    const float tent[4] = float[4](1.0, 3.0, 3.0, 1.0);
    vec4 sum = vec4(0.0);  // tensor and depth
    float weightSum = 0.0;
    for (int b = 0; b < 4; ++b) {
        for (int a = 0; a < 4; ++a) {
            if (!connectedFullTensor(children[b][a], front, params.depthThreshold)) continue;
            const float weight = tent[a] * tent[b];
            sum += weight * children[b][a];
            weightSum += weight;
        }
    }
    imageStore(coarseTensor, p, sum / weightSum);
}
