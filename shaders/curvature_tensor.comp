#version 450
#extension GL_GOOGLE_include_directive : require
// Finite-difference curvature tensor of the G-buffer at full resolution
// (docs/shape_analysis.md), the start of both scale paths; with LW_CURVATURE_RESULT (diffusion
// with 0 passes) it writes the curvature itself.
#include "include/curvature.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0) uniform sampler2D normal;  // G-buffer: xyz normal, w coverage
layout(set = 0, binding = 1) uniform sampler2D depth;
// LW_CURVATURE_RESULT: the node's output (kappa_u, kappa_v, u.x, u.y) in rgba16f, 0 where no
// tensor; else the tensor (xx, xy, yy, signed depth) in rgba32f.
#ifdef LW_CURVATURE_RESULT
layout(set = 0, binding = 2, rgba16f) uniform writeonly image2D result;
#else
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D result;
#endif

layout(push_constant) uniform Params {
    float depthThreshold;
} params;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (!insideImage(p, imageSize(result))) return;
    const vec4 tensor = curvatureTensor(normal, depth, p, params.depthThreshold);
#ifdef LW_CURVATURE_RESULT
    imageStore(result, p, curvatureOf(tensor));
#else
    imageStore(result, p, tensor);
#endif
}
