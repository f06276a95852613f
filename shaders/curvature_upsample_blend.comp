#version 450
#extension GL_GOOGLE_include_directive : require
// Final full-resolution pass of the pyramid path (docs/shape_analysis.md): the tensors of
// the two levels around sigma brought to full resolution by depth-guided bilinear
// upsampling, mixed, and eigen-decomposed. Level 0 is computed here from the G-buffer.
#include "include/curvature.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0) uniform sampler2D normal;  // G-buffer: xyz normal, w coverage
layout(set = 0, binding = 1) uniform sampler2D depth;
// Tensor levels (xx, xy, yy, depth); lowerTensor is not read when lowerLevel is 0, and
// upperTensor not when upperWeight is 0 (bind any tensor level there).
layout(set = 0, binding = 2) uniform sampler2D lowerTensor;
layout(set = 0, binding = 3) uniform sampler2D upperTensor;
layout(set = 0, binding = 4, rgba32f) uniform writeonly image2D curvature;

// From lw::reference::levelBlend(sigma, topPyramidLevel(width, height)).
layout(push_constant) uniform Params {
    float depthThreshold;
    float upperWeight;
    int lowerLevel;
    int upperLevel;
} params;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (!insideImage(p, imageSize(curvature))) return;
    vec2 s;
    float pixelDepth;
    if (!surfaceSample(normal, depth, p, s, pixelDepth)) {
        imageStore(curvature, p, vec4(0.0));
        return;
    }
    vec3 baseTensor;
    float baseDepth;
    const bool hasBase = curvatureTensor(normal, depth, p, params.depthThreshold, 1.0, baseTensor, baseDepth);

    vec3 lower = baseTensor;
    const bool hasLower = params.lowerLevel == 0
                              ? hasBase
                              : upsampleTensor(lowerTensor, params.lowerLevel, p, pixelDepth, params.depthThreshold, lower);
    vec3 upper = vec3(0.0);
    const bool hasUpper = params.upperWeight > 0.0 &&
                          upsampleTensor(upperTensor, params.upperLevel, p, pixelDepth, params.depthThreshold, upper);
    // A level without a qualifying tap drops out and the other takes its weight.
    const float lowerWeight = hasLower ? 1.0 - params.upperWeight : 0.0;
    const float upperWeight = hasUpper ? params.upperWeight : 0.0;
    vec4 result = vec4(0.0);
    if (lowerWeight + upperWeight > 0.0) {
        result = eigenDecompose((lower * lowerWeight + upper * upperWeight) / (lowerWeight + upperWeight));
    } else if (hasBase) {
        result = eigenDecompose(baseTensor);
    }
    imageStore(curvature, p, result);
}
