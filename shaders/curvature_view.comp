#version 450
// Debug view of the ShapeAnalysis output (passes/curvature_view.hpp): linear colour with
// flat surfaces grey, convex curvature warm and concave cool, amounts from each principal
// curvature over `range`; optional principal-direction (u) glyphs on a grid.

layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0) uniform sampler2D curvature;  // kappa_u, kappa_v, u.x, u.y
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2D color;

layout(push_constant) uniform Params {
    float range;         // curvature (1/px) shown at full saturation
    uint glyphs;         // != 0: draw u glyphs
    int glyphSpacing;    // grid cell size in pixels
} params;

const vec3 kFlat = vec3(0.18);
const vec3 kConvex = vec3(1.0, 0.35, 0.05);
const vec3 kConcave = vec3(0.05, 0.35, 1.0);
const vec3 kGlyph = vec3(1.0);

// Every covered pixel has |u| = 1; background and flagged pixels hold 0.
bool covered(vec4 c) { return dot(c.zw, c.zw) > 0.25; }

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    const ivec2 size = imageSize(color);
    if (any(greaterThanEqual(p, size))) return;
    const vec4 c = texelFetch(curvature, p, 0);
    vec4 result = vec4(0.0);
    if (covered(c)) {
        const vec2 amount = clamp(c.xy / params.range, -1.0, 1.0);
        const float convex = 0.5 * (max(amount.x, 0.0) + max(amount.y, 0.0));
        const float concave = 0.5 * (max(-amount.x, 0.0) + max(-amount.y, 0.0));
        result = vec4(kFlat * (1.0 - convex - concave) + kConvex * convex + kConcave * concave, 1.0);
    }
    if (params.glyphs != 0u) {
        // A segment along u through the centre of p's grid cell, its length from |kappa_u|.
        const float spacing = float(params.glyphSpacing);
        const vec2 centre = (floor(vec2(p) / spacing) + 0.5) * spacing;
        const vec4 atCentre = texelFetch(curvature, clamp(ivec2(centre), ivec2(0), size - 1), 0);
        if (covered(atCentre)) {
            const vec2 direction = vec2(atCentre.z, -atCentre.w);  // u is y up, rows go down
            const vec2 offset = vec2(p) + 0.5 - centre;
            const float halfLength = 0.45 * spacing * min(abs(atCentre.x) / params.range, 1.0);
            if (abs(dot(offset, direction)) <= halfLength && abs(dot(offset, vec2(-direction.y, direction.x))) <= 0.5)
                result = vec4(kGlyph, 1.0);
        }
    }
    imageStore(color, p, result);
}
