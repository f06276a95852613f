#version 450
// G-buffer attachments (formats and conventions in docs/gbuffer.md).
layout(push_constant) uniform GBufferCamera {
    mat4 view;
    mat4 projection;
} camera;

// Twin of lw::GpuMaterial (gpu_scene.hpp).
struct GpuMaterial {
    vec4 baseColorFactor;
    float roughness;
    float metallic;
    vec2 padding;
};
layout(std430, set = 0, binding = 0) readonly buffer Materials { GpuMaterial materials[]; };
layout(set = 0, binding = 1) uniform sampler2D baseColorTexture;

layout(location = 0) in vec3 viewPosition;
layout(location = 1) in vec3 viewNormal;
layout(location = 2) in vec2 texCoord;
layout(location = 3) flat in uint material;
layout(location = 4) in vec3 colorComplement;  // 1 - linear vertex colour (gbuffer.vert)

layout(location = 0) out vec4 outNormal;  // xyz unit view-space normal toward the eye, w coverage
layout(location = 1) out float outDepth;  // linear view depth -z
layout(location = 2) out vec4 outAlbedo;  // linear base color, roughness

void main() {
    // A perspective projection has -1 in column 2, row 3 (w = -z); an orthographic one 0.
    const bool perspective = camera.projection[2][3] != 0.0;
    const vec3 toEye = perspective ? -viewPosition : vec3(0.0, 0.0, 1.0);
    vec3 n = normalize(viewNormal);
    const vec3 eye = normalize(toEye);
    const float facing = dot(n, eye);
    // Toward the eye: a back face (a sheet seen from behind) shows its other side, -n. On a front
    // face the interpolated normal can tip past the silhouette (smooth normals of flat facets);
    // mirrored about the view plane it stays continuous there, where -n would turn it inside out.
    if (facing < 0.0) n = gl_FrontFacing ? n - 2.0 * facing * eye : -n;
    outNormal = vec4(n, 1.0);
    outDepth = -viewPosition.z;
    const GpuMaterial m = materials[material];
    const vec3 vertexColor = 1.0 - colorComplement;
    outAlbedo = vec4(m.baseColorFactor.rgb * texture(baseColorTexture, texCoord).rgb * vertexColor, m.roughness);
}
