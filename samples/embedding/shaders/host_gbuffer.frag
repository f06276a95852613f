#version 450
// Outputs in lightwarp's G-buffer conventions (docs/gbuffer.md): unit view-space normal
// facing the eye with coverage in w, linear depth along -z, linear albedo with roughness.
layout(push_constant) uniform HostCamera {
    mat4 view;
    mat4 projection;
} camera;

layout(location = 0) in vec3 viewPosition;
layout(location = 1) in vec3 viewNormal;
layout(location = 2) in vec4 material;

layout(location = 0) out vec4 outNormal;
layout(location = 1) out float outDepth;
layout(location = 2) out vec4 outAlbedo;

void main() {
    const bool perspective = camera.projection[2][3] != 0.0;
    const vec3 toEye = perspective ? -viewPosition : vec3(0.0, 0.0, 1.0);
    vec3 n = normalize(viewNormal);
    // Turned toward the eye as lightwarp's GBuffer does: -n on a back face, mirrored about the
    // view plane on a front face whose smooth normal tips past the silhouette.
    const vec3 eye = normalize(toEye);
    const float facing = dot(n, eye);
    if (facing < 0.0) n = gl_FrontFacing ? n - 2.0 * facing * eye : -n;
    outNormal = vec4(n, 1.0);
    outDepth = -viewPosition.z;
    outAlbedo = material;
}
