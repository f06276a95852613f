#version 450
#extension GL_GOOGLE_include_directive : require
// ToneMap node, automatic exposure step 1 of 2 (docs/tone_map.md): every invocation sums
// ln(luminance) over its metered pixels (lw_isMetered) of one tile of the image, for covered
// pixels and for all pixels, into a partial of its own. No shared memory and no barrier: on lavapipe a
// workgroup barrier costs a coroutine switch per 8 invocations, which made a per-workgroup
// tree 3 to 4 times dearer than the pixel reads. The grid is at most 16 x 16 tiles of 8 x 8
// invocations whatever the resolution, so the final step (tone_map_exposure.comp) reduces
// at most 16384 partials. fp32 sums; no float atomics.
#include "include/tone_map.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0) uniform sampler2D radiance;
layout(set = 0, binding = 1, std430) writeonly buffer Partials {
    LwMeterPartial partials[];
} meter;

layout(push_constant) uniform Params {
    ivec2 tileSize;  // pixels per workgroup
} params;

void main() {
    const ivec2 size = textureSize(radiance, 0);
    const ivec2 origin = ivec2(gl_WorkGroupID.xy) * params.tileSize;
    const ivec2 end = min(origin + params.tileSize, size);
    float coveredSum = 0.0, allSum = 0.0;
    uint coveredCount = 0u, allCount = 0u;
    for (int y = origin.y + int(gl_LocalInvocationID.y); y < end.y; y += int(gl_WorkGroupSize.y)) {
        for (int x = origin.x + int(gl_LocalInvocationID.x); x < end.x; x += int(gl_WorkGroupSize.x)) {
            const vec4 hdr = texelFetch(radiance, ivec2(x, y), 0);
            if (!lw_isMetered(hdr.rgb)) continue;
            const float logL = lw_meteredLogLuminance(hdr.rgb);
            allSum += logL;
            ++allCount;
            if (lw_isCovered(hdr.a)) {
                coveredSum += logL;
                ++coveredCount;
            }
        }
    }
    const uint workgroup = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    meter.partials[workgroup * gl_WorkGroupSize.x * gl_WorkGroupSize.y + gl_LocalInvocationIndex] =
        LwMeterPartial(coveredSum, allSum, coveredCount, allCount);
}
