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

layout(location = 0) out vec3 viewPosition;
layout(location = 1) out vec3 viewNormal;
layout(location = 2) out vec2 texCoord;
layout(location = 3) flat out uint material;

void main() {
    const vec4 p = camera.view * vec4(position, 1.0);
    viewPosition = p.xyz;
    // The view matrix is a rotation plus a translation: its 3x3 part maps normals too.
    viewNormal = mat3(camera.view) * normal;
    texCoord = uv;
    material = uint(gl_InstanceIndex);
    gl_Position = camera.projection * p;
}
