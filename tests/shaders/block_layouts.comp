#version 450
// std140 / std430 padding cases for the block-member reflection (test_block_layouts.cpp
// derives every offset by hand from the GLSL layout rules).
layout(local_size_x = 1) in;

struct Inner {
    vec3 direction;
    float weight;
    vec2 uv;
};

layout(std140, set = 0, binding = 0) uniform Std140Block {
    vec3 a;
    float b;
    vec2 pairs[3];
    float c;
    Inner inner;
    mat3 m;
    float d;
} ubo;

layout(std430, set = 0, binding = 1) buffer Std430Block {
    vec3 a;
    float b;
    vec2 pairs[3];
    float c;
    Inner inner;
    mat3 m;
    float d;
    Inner items[];
} ssbo;

layout(push_constant) uniform Push {
    vec3 a;
    float b;
    vec2 pairs[2];
    Inner inner;
    int last;
} push;

void main() {
    ssbo.d = ubo.a.x + ubo.b + ubo.pairs[2].y + ubo.c + ubo.inner.weight + ubo.m[1].z + ubo.d + push.a.y + push.b +
             push.pairs[1].x + push.inner.uv.y + float(push.last);
    ssbo.items[1].weight = ssbo.inner.weight;
}
