#version 450
#extension GL_GOOGLE_include_directive : require
// Screen-space cavity (passes/screen_cavity.hpp, docs/techniques.md): the colour times
// clamp(1 + curvature, 0, 4), the curvature from the view-space normals `offset` pixels up,
// down, right and left, 0 unless all four are covered and connected in depth to the pixel.
#include "include/cavity.glsl"
#include "include/curvature.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0) uniform sampler2D normal;  // G-buffer: xyz normal, w coverage
layout(set = 0, binding = 1) uniform sampler2D depth;
layout(set = 0, binding = 2) uniform sampler2D color;
layout(set = 0, binding = 3, rgba32f) uniform writeonly image2D result;

layout(push_constant) uniform Params {
    float ridgeControl;
    float valleyControl;
    int offset;
    float depthEdge;  // relative depth jump that separates two surfaces
} params;

// 0 at background, at the image border and where a neighbour lies across a depth edge.
float curvatureAt(ivec2 p) {
    vec2 centreS;
    float centreDepth;
    if (!surfaceSample(normal, depth, p, centreS, centreDepth)) return 0.0;
    // Rows count from the top, so "up" on the screen is -j.
    const ivec2 steps[4] = ivec2[4](ivec2(0, -params.offset), ivec2(0, params.offset), ivec2(params.offset, 0),
                                    ivec2(-params.offset, 0));
    vec2 s[4];
    for (int k = 0; k < 4; ++k)
        if (!connectedSample(normal, depth, p + steps[k], centreDepth, params.depthEdge, s[k])) return 0.0;
    const float divergence = lw_cavityDivergence(s[0].y, s[1].y, s[2].x, s[3].x);
    return lw_cavityCurvature(divergence, params.ridgeControl, params.valleyControl);
}

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (!insideImage(p, imageSize(result))) return;
    const vec4 c = texelFetch(color, p, 0);
    imageStore(result, p, vec4(c.rgb * lw_cavityShading(curvatureAt(p)), c.a));
}
