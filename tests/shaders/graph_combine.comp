#version 450
// result = first * scale + second (second read through a sampler when SAMPLED_SECOND).
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D first;
#ifdef SAMPLED_SECOND
layout(set = 0, binding = 1) uniform sampler2D second;
#else
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D second;
#endif
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D result;
layout(push_constant) uniform Params { float scale; } params;
void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(result)))) return;
#ifdef SAMPLED_SECOND
    const vec4 b = texelFetch(second, p, 0);
#else
    const vec4 b = imageLoad(second, p);
#endif
    imageStore(result, p, imageLoad(first, p) * params.scale + b);
}
