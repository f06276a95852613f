#version 450
// In-place update: value = value * scale + 1 (a modify() pass).
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform image2D value;
layout(push_constant) uniform Params { float scale; } params;
void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(value)))) return;
    imageStore(value, p, imageLoad(value, p) * params.scale + 1.0);
}
