#version 450
// Writes f(x) = x * scale + sin(x) for every input, and a 2D function into an image.
layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0) readonly buffer Inputs { float values[]; } inputs;
layout(set = 0, binding = 1) writeonly buffer Outputs { float values[]; } outputs;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D field;

layout(push_constant) uniform Params {
    float scale;
    uint count;
    ivec2 fieldSize;
} params;

void main() {
    const ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    const uint index = uint(pixel.y * params.fieldSize.x + pixel.x);
    if (pixel.x >= params.fieldSize.x || pixel.y >= params.fieldSize.y) return;
    if (index < params.count) {
        const float x = inputs.values[index];
        outputs.values[index] = x * params.scale + sin(x);
    }
    const vec2 p = vec2(pixel) / vec2(params.fieldSize);
    imageStore(field, pixel, vec4(p.x * p.y, p.x - p.y, params.scale * p.x, 1.0));
}
