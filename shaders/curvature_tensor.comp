#version 450
#extension GL_GOOGLE_include_directive : require
// Finite-difference curvature tensor at one resolution (docs/shape_analysis.md): after
// diffusion it writes the curvature itself, for a pyramid level the tensor.
#include "include/curvature.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// xy = s, w = coverage: the last diffusion output, or a pyramid level.
layout(set = 0, binding = 0) uniform sampler2D surfaceNormal;
layout(set = 0, binding = 1) uniform sampler2D surfaceDepth;
// outputCurvature != 0: (kappa_u, kappa_v, u.x, u.y), 0 where no tensor;
// else the level's tensor (xx, xy, yy, depth), depth 0 where no tensor.
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D result;

layout(push_constant) uniform Params {
    float depthThreshold;
    float unitScale;  // 1 / 2^level: tensors in 1 / full-resolution pixel
    uint outputCurvature;
} params;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (!insideImage(p, imageSize(result))) return;
    vec3 tensor;
    float depth;
    const bool valid = curvatureTensor(surfaceNormal, surfaceDepth, p, params.depthThreshold, params.unitScale, tensor, depth);
    if (params.outputCurvature != 0u) {
        imageStore(result, p, valid ? eigenDecompose(tensor) : vec4(0.0));
    } else {
        imageStore(result, p, valid ? vec4(tensor, depth) : vec4(0.0));
    }
}
