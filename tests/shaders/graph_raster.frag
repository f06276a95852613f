#version 450
// color = (pixel.x * k, pixel.y * k, k, 1) from the fragment position.
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
layout(push_constant) uniform Params { float k; } params;
void main() {
    const vec2 p = floor(gl_FragCoord.xy);
    color = vec4(p.x * params.k, p.y * params.k, params.k, 1.0);
}
