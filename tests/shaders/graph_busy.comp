#version 450
// Work proportional to `iterations`, for profiler tests.
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform image2D value;
layout(push_constant) uniform Params { uint iterations; } params;
void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(value)))) return;
    vec4 v = imageLoad(value, p);
    for (uint i = 0; i < params.iterations; ++i) v = sin(v * 1.0001 + 0.5);
    imageStore(value, p, v);
}
