#version 450
// The host application's own G-buffer raster (not a lightwarp shader): it writes what
// lightwarp's nodes read, in the conventions of docs/gbuffer.md.
layout(push_constant) uniform HostCamera {
    mat4 view;
    mat4 projection;
} camera;

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec4 albedoRoughness;  // the host's vertex format carries the material

layout(location = 0) out vec3 viewPosition;
layout(location = 1) out vec3 viewNormal;
layout(location = 2) out vec4 material;

void main() {
    const vec4 p = camera.view * vec4(position, 1.0);
    viewPosition = p.xyz;
    viewNormal = mat3(camera.view) * normal;  // the view matrix is rigid
    material = albedoRoughness;
    gl_Position = camera.projection * p;
}
