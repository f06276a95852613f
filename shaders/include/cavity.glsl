// Screen-space cavity ("screen" curvature of Blender's Workbench), GLSL twin of
// passes/include/lightwarp/cavity.hpp (docs/techniques.md). The controls come from the host
// (lw::cavityRidgeControl, lw::cavityValleyControl).
#ifndef LW_CAVITY_GLSL
#define LW_CAVITY_GLSL

// x (1 - x k) up to its maximum, 0.25 / k at x = 0.5 / k, and that maximum beyond.
float lw_cavitySoftClamp(float x, float control) {
    if (x < 0.5 / control) return x * (1.0 - x * control);
    return 0.25 / control;
}

// The divergence of the view-space normal (y up) one offset away; up is the row above.
float lw_cavityDivergence(float upY, float downY, float rightX, float leftX) {
    return (upY - downY) + (rightX - leftX);
}

float lw_cavityCurvature(float divergence, float ridgeControl, float valleyControl) {
    if (divergence < 0.0) return -2.0 * lw_cavitySoftClamp(-divergence, valleyControl);
    return 2.0 * lw_cavitySoftClamp(divergence, ridgeControl);
}

// What the colour is multiplied by.
float lw_cavityShading(float curvature) {
    return clamp(1.0 + curvature, 0.0, 4.0);
}
#endif
