#version 450
// target = (x * a + y * b + c, ...) : a known function of the pixel.
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform writeonly image2D target;
layout(push_constant) uniform Params { vec4 coefficients; } params;
void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(target)))) return;
    const vec4 k = params.coefficients;
    imageStore(target, p, vec4(p.x * k.x + p.y * k.y + k.z, p.x * k.w, p.y, 1.0));
}
