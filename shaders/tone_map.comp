#version 450
#extension GL_GOOGLE_include_directive : require
// ToneMap node (docs/tone_map.md): linear HDR radiance to display-ready sRGB-encoded
// values, stored in an R8G8B8A8_UNORM image (the bytes are sRGB codes; no _SRGB format
// encodes them again), at the EV of the exposure record (measured by tone_map_meter.comp
// and tone_map_exposure.comp, or another ToneMap's). Alpha: 1 (opaque background), or the
// input's clamped to [0, 1] (transparent).
#include "include/tone_map.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// texelFetch through a sampler reads any color format.
layout(set = 0, binding = 0) uniform sampler2D radiance;
layout(set = 0, binding = 1, rgba8) uniform writeonly image2D display;
layout(set = 0, binding = 2, std430) readonly buffer Exposure {
    LwExposureRecord record;
} exposure;

layout(push_constant) uniform Params {
    int toneOperator;  // LW_TONE_*
    uint opaque;       // != 0: alpha 1
    float evOffset;    // added to the record's EV (a connected record: the node's `exposure`)
} params;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(display)))) return;
    const vec4 hdr = texelFetch(radiance, p, 0);
    const float alpha = params.opaque != 0u ? 1.0 : clamp(hdr.a, 0.0, 1.0);
    imageStore(display, p, vec4(lw_toneMap(hdr.rgb, exp2(exposure.record.ev + params.evOffset), params.toneOperator), alpha));
}
