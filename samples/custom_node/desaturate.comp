#version 450
// Blend toward Rec. 709 luminance (computed on the display values: an example, not color science).
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0) uniform sampler2D source;
layout(set = 0, binding = 1, rgba8) uniform writeonly image2D target;
layout(push_constant) uniform Params { float amount; } params;
void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(target)))) return;
    const vec4 color = texelFetch(source, p, 0);
    const float luminance = dot(color.rgb, vec3(0.2126, 0.7152, 0.0722));
    imageStore(target, p, vec4(mix(color.rgb, vec3(luminance), params.amount), color.a));
}
