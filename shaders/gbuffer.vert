#version 450
// G-buffer geometry: view-space position and normal per vertex (docs/gbuffer.md). The
// draw's firstInstance carries its material index.
layout(push_constant) uniform GBufferCamera {
    mat4 view;
    mat4 projection;
} camera;

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
layout(location = 3) in vec4 color;  // R8G8B8A8_UNORM of sRGB-encoded values

layout(location = 0) out vec3 viewPosition;
layout(location = 1) out vec3 viewNormal;
layout(location = 2) out vec2 texCoord;
layout(location = 3) flat out uint material;
// 1 - the linear vertex colour: white vertices interpolate to exactly 0 whatever the
// rasterizer's rounding, so meshes without colours keep their albedo bit for bit.
layout(location = 4) out vec3 colorComplement;

vec3 linearFromSrgb(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), greaterThan(c, vec3(0.04045)));
}

void main() {
    const vec4 p = camera.view * vec4(position, 1.0);
    viewPosition = p.xyz;
    // The view matrix is a rotation plus a translation: its 3x3 part maps normals too.
    viewNormal = mat3(camera.view) * normal;
    texCoord = uv;
    colorComplement = 1.0 - linearFromSrgb(color.rgb);
    material = uint(gl_InstanceIndex);
    gl_Position = camera.projection * p;
}
