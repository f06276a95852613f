#version 450
#extension GL_GOOGLE_include_directive : require
// ToneMap node (docs/tone_map.md): linear HDR radiance to display-ready sRGB-encoded
// values, stored in an R8G8B8A8_UNORM image (the bytes are sRGB codes; no _SRGB format
// encodes them again). Alpha is copied, clamped to [0, 1].
#include "include/tone_map.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// texelFetch through a sampler reads any color format.
layout(set = 0, binding = 0) uniform sampler2D radiance;
layout(set = 0, binding = 1, rgba8) uniform writeonly image2D display;

layout(push_constant) uniform Params {
    float exposureScale;  // 2^EV
    int toneOperator;     // LW_TONE_*
} params;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(display)))) return;
    const vec4 hdr = texelFetch(radiance, p, 0);
    imageStore(display, p, vec4(lw_toneMap(hdr.rgb, params.exposureScale, params.toneOperator), clamp(hdr.a, 0.0, 1.0)));
}
