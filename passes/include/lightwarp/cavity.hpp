#pragma once
// Screen-space cavity, the "screen" curvature of Blender's Workbench (docs/techniques.md): a
// pixel's curvature is the divergence of the view-space normal across its four neighbours,
// softly clamped by the ridge and valley factors, and it scales the colour. Templated on the
// scalar so CPU references run in double; the GLSL twin is shaders/include/cavity.glsl (same
// formulas, same operation order, `lw_` prefix). The controls are computed here, on the host,
// as Blender does, and reach the shader as push constants.
#include <algorithm>
#include <concepts>

namespace lw {

// The soft clamp's control of a ridge or valley factor: Blender's scale / max(factor^2, 1e-4).
// The floor keeps a factor of 0 finite (its soft clamp is then ~0 everywhere).
template <std::floating_point T>
T cavityControl(T factor, T scale) {
    return scale / std::max(factor * factor, T(1e-4));
}
template <std::floating_point T>
T cavityRidgeControl(T ridge) {
    return cavityControl(ridge, T(0.5));
}
template <std::floating_point T>
T cavityValleyControl(T valley) {
    return cavityControl(valley, T(0.7));
}

// x (1 - x k) up to its maximum, 0.25 / k at x = 0.5 / k, and that maximum beyond: the
// curvature grows linearly for small x and saturates smoothly (C1 at the knee).
template <std::floating_point T>
T cavitySoftClamp(T x, T control) {
    if (x < T(0.5) / control) return x * (T(1) - x * control);
    return T(0.25) / control;
}

// The divergence of the view-space normal (y up) one offset away: up is the row above on the
// screen, so a convex surface (normals spreading outwards) gives d > 0.
template <std::floating_point T>
T cavityDivergence(T upY, T downY, T rightX, T leftX) {
    return (upY - downY) + (rightX - leftX);
}

// Ridges (d >= 0) positive, up to ridge^2; valleys negative, down to -valley^2 / 1.4.
template <std::floating_point T>
T cavityCurvature(T divergence, T ridgeControl, T valleyControl) {
    if (divergence < T(0)) return T(-2) * cavitySoftClamp(-divergence, valleyControl);
    return T(2) * cavitySoftClamp(divergence, ridgeControl);
}

// What the colour is multiplied by.
template <std::floating_point T>
T cavityShading(T curvature) {
    return std::clamp(T(1) + curvature, T(0), T(4));
}

}  // namespace lw
