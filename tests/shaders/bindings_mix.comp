#version 450
// Every descriptor type the engine reflects, at scattered set/binding numbers.
layout(local_size_x = 4, local_size_y = 2, local_size_z = 1) in;

layout(set = 0, binding = 0) uniform Camera { mat4 viewProjection; vec4 eye; } camera;
layout(set = 0, binding = 3) buffer Particles { vec4 positions[]; };
layout(set = 0, binding = 1, rgba16f) uniform readonly image2D normalImage;
layout(set = 1, binding = 0) uniform sampler2D environment;
layout(set = 1, binding = 2, r32f) uniform writeonly image2D depthOut;
layout(set = 1, binding = 4) uniform sampler2D lut[3];

layout(push_constant) uniform Params {
    mat4 transform;
    vec3 color;
    float strength;
    int mode;
} params;

void main() {
    const ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    vec4 n = imageLoad(normalImage, pixel) + texture(environment, vec2(0.5)) + texture(lut[2], vec2(0.1));
    positions[pixel.x] = camera.viewProjection * params.transform * n + camera.eye * params.strength + vec4(params.color, params.mode);
    imageStore(depthOut, pixel, vec4(n.x));
}
