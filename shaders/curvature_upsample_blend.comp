#version 450
#extension GL_GOOGLE_include_directive : require
// Final full-resolution pass of the pyramid path (docs/shape_analysis.md): the tensors of
// the two levels around sigma brought to full resolution by depth-guided bilinear
// upsampling, mixed, and eigen-decomposed. Level 0 is the pixel's own tensor.
#include "include/curvature.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// Level 0: the full-resolution finite-difference tensor (xx, xy, yy, signed depth).
layout(set = 0, binding = 0) uniform sampler2D baseTensor;
// Tensor levels (xx, xy, yy, depth); lowerTensor is not read when lowerLevel is 0, and
// upperTensor not when upperWeight is 0 (bind any tensor level there).
layout(set = 0, binding = 1) uniform sampler2D lowerTensor;
layout(set = 0, binding = 2) uniform sampler2D upperTensor;
layout(set = 0, binding = 3, rgba16f) uniform writeonly image2D curvature;  // the node's output

// From lw::levelBlend(sigma, topPyramidLevel(width, height)).
layout(push_constant) uniform Params {
    float depthThreshold;
    float upperWeight;
    int lowerLevel;
    int upperLevel;
} params;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (!insideImage(p, imageSize(curvature))) return;
    const vec4 base = texelFetch(baseTensor, p, 0);
    if (base.w == 0.0) {  // background, or no connected neighbour (flagged)
        imageStore(curvature, p, vec4(0.0));
        return;
    }
    const float pixelDepth = abs(base.w);
    vec3 lower = base.xyz;
    const bool hasLower = params.lowerLevel == 0
                              ? base.w > 0.0
                              : upsampleTensor(lowerTensor, params.lowerLevel, p, pixelDepth, params.depthThreshold, lower);
    vec3 upper = vec3(0.0);
    const bool hasUpper = params.upperWeight > 0.0 &&
                          upsampleTensor(upperTensor, params.upperLevel, p, pixelDepth, params.depthThreshold, upper);
    // A level without a qualifying tap drops out and the other takes its weight; with
    // neither, the pixel keeps its own (full or partial) tensor.
    const float lowerWeight = hasLower ? 1.0 - params.upperWeight : 0.0;
    const float upperWeight = hasUpper ? params.upperWeight : 0.0;
    const vec3 tensor = lowerWeight + upperWeight > 0.0
                            ? (lower * lowerWeight + upper * upperWeight) / (lowerWeight + upperWeight)
                            : base.xyz;
    imageStore(curvature, p, eigenDecompose(tensor));
}
