#ifndef LW_VIEW_GLSL
#define LW_VIEW_GLSL
// View-space reconstruction from linear depth; twin of lw::ViewUniforms (frame_inputs.hpp).
// Embed `LwView view;` in a push-constant block.
struct LwView {
    mat4 inverseProjection;
    vec2 extent;
    int orthographic;
    float padding;
};

vec3 lw_viewPosition(LwView view, ivec2 pixel, float depth) {
    const vec2 ndc = (vec2(pixel) + 0.5) / view.extent * 2.0 - 1.0;
    vec4 nearPoint = view.inverseProjection * vec4(ndc, 0.0, 1.0);
    nearPoint /= nearPoint.w;
    if (view.orthographic != 0) return vec3(nearPoint.xy, -depth);
    return nearPoint.xyz * (depth / -nearPoint.z);
}

vec3 lw_toEye(LwView view, ivec2 pixel, float depth) {
    if (view.orthographic != 0) return vec3(0.0, 0.0, 1.0);
    return normalize(-lw_viewPosition(view, pixel, depth));
}
#endif
