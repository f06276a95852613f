#version 450
// One mip of an environment map from the previous level (docs/environment.md): the 2x2
// box average of the texels below each destination texel. Sizes halve rounding down
// (Vulkan's mip rule), so a source dimension of 1 is clamped and reused, and an odd one
// drops its last row or column.
layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0, rgba16f) uniform readonly image2D source;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2D destination;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(destination)))) return;
    const ivec2 last = imageSize(source) - 1;
    vec4 sum = vec4(0.0);
    for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) sum += imageLoad(source, min(2 * p + ivec2(a, b), last));
    imageStore(destination, p, 0.25 * sum);
}
