#pragma once
// Radiance scaling (Vergne, Barla, Granier, Schlick, I3D 2010) as MeshLab's filter computes it
// at the finest scale (docs/techniques.md): a curvature c in [-1, 1] from the divergence of a
// foreshortened gradient buffer, cut at silhouettes by a depth weight, scales the shading
// value s by sigma(s, c). Templated on the scalar so CPU references run in double; the GLSL
// twin is shaders/include/radiance_scaling.glsl (same formulas, same operation order, `lw_`
// prefix).
#include <algorithm>
#include <cmath>
#include <concepts>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace lw {

// The node's `display`, as shaders/radiance_scaling.comp numbers it.
enum class RadianceDisplay { Lambert, ColorDescriptor, GreyDescriptor, Radiance, LitSphere };

// The factor MeshLab's gradient buffer multiplies -(n.x, n.y) by: (1 / max(n.z, 0.01))^0.4, a
// fixed foreshortening that strengthens the curvature towards silhouettes.
template <std::floating_point T>
T radianceGradientScale(T normalZ) {
    return std::pow(T(1) / std::max(normalZ, T(0.01)), T(0.4));
}

// c0 = -(hxx + hyy) / 2 from the gradient buffer one pixel right/left (hxx) and up/down (hyy,
// up is the row above): the negated divergence of g, > 0 on a convex surface.
template <std::floating_point T>
T radianceCurvatureFromGradient(T rightX, T leftX, T upY, T downY) {
    return -((rightX - leftX) + (upY - downY)) / T(2);
}

// c = clamp(tanh(c0 * 15 e / 3.11622), -1, 1) with e the enhancement (0..1).
template <std::floating_point T>
T radianceCurvature(T c0, T enhancement) {
    return std::clamp(std::tanh(c0 * T(15) * enhancement / T(3.11622)), T(-1), T(1));
}

// GLSL's smoothstep.
template <std::floating_point T>
T radianceSmoothstep(T edge0, T edge1, T x) {
    const T t = std::clamp((x - edge0) / (edge1 - edge0), T(0), T(1));
    return t * t * (T(3) - T(2) * t);
}

// One neighbour's share of the silhouette weight w (the mean over the 8 neighbours) from the
// normalized depth difference: 1 below 0.03, 0 above 0.04.
template <std::floating_point T>
T radianceSilhouetteTerm(T normalizedDepthDifference) {
    return radianceSmoothstep(T(0.96), T(0.97), std::max(T(1) - std::abs(normalizedDepthDifference), T(0.9)));
}

// The normalized depth difference of a neighbour: relative to the pixel's linear depth, so
// that the cut does not depend on the scene's size or distance (a background neighbour,
// depth 0, differs by 1).
template <std::floating_point T>
T radianceNormalizedDepthDifference(T neighbourDepth, T depth) {
    return (neighbourDepth - depth) / depth;
}

// c <- c * max(w - 0.5, 0): at most half the curvature in the interior, none within a pixel of
// a silhouette.
template <std::floating_point T>
T radianceWeightedCurvature(T c, T silhouetteWeight) {
    return c * std::max(silhouetteWeight - T(0.5), T(0));
}

// The `analysis` source's c0: the mean curvature of the ShapeAnalysis tensor, times 2 (c0 is
// the divergence, kappa_u + kappa_v, on a surface facing the viewer) and the analysis scale
// max(sigma, 1) (the dimensionless curvature of METHOD section 3), so that at the finest scale
// it equals MeshLab's c0 where n.z = 1.
template <std::floating_point T>
T radianceCurvatureFromAnalysis(T kappaU, T kappaV, T analysisScale) {
    return (kappaU + kappaV) * std::max(analysisScale, T(1));
}

// The anisotropic form's c0: the normal curvature along the unit screen direction t (view
// plane, x right, y up), kappa_u (u.t)^2 + kappa_v (v.t)^2 with v = (-u.y, u.x), times 2 and
// max(sigma, 1), so that at a round point (kappa_u = kappa_v) it is the mean form's c0. A
// flagged pixel (u = 0) gives 0, as the mean form does for its zero curvatures.
template <std::floating_point T>
T radianceDirectionalCurvatureFromAnalysis(T kappaU, T kappaV, T ux, T uy, T tx, T ty, T analysisScale) {
    const T along = ux * tx + uy * ty, across = ux * ty - uy * tx;
    return T(2) * (kappaU * along * along + kappaV * across * across) * std::max(analysisScale, T(1));
}

// sigma(s, beta) = (alpha e^-beta + s (1 - alpha - alpha e^-beta)) / (alpha + s (e^-beta -
// alpha - alpha e^-beta)), alpha = 0.1: 1 for beta = 0, e^beta at s = 1, e^-beta at s = 0.
// Evaluated as 1 + (1 - e^-beta) (s - alpha) / (the denominator), the same function (the
// numerator minus the denominator is (1 - e^-beta) (s - alpha)), so that beta = 0 gives exactly
// 1 whatever the precision of the division: flat pixels keep their colour bit for bit. The
// OfDecay form takes e^-beta, which a pixel's many shading values share (the lighting pass's
// radiance scaling per light).
template <std::floating_point T>
T radianceScalingFunctionOfDecay(T s, T decay) {
    const T alpha = T(0.1);
    return T(1) + (T(1) - decay) * (s - alpha) / (alpha + s * (decay - alpha - alpha * decay));
}
template <std::floating_point T>
T radianceScalingFunction(T s, T beta) {
    return radianceScalingFunctionOfDecay(s, std::exp(-beta));
}

// The `radiance` display's shading value: the luminance of the input radiance at the
// ToneMap's linear exposure factor 2^EV, clamped to sigma's domain [0, 1].
template <std::floating_point T>
T radianceExposedShading(T luminance, T exposureScale) {
    return std::clamp(exposureScale * luminance, T(0), T(1));
}

// The procedural lit spheres, at the texture coordinate uv = n.xy / 2 + 1/2 (uv.y up): a clay
// sphere of base colour `base`, its normal m = (2 uv - 1, sqrt(1 - |2 uv - 1|^2)) (uv beyond
// the unit disc pulled onto its rim), lit by a key light from the upper left-front l = (-0.48,
// 0.6, 0.64), a unit vector:
// base (1/4 + 3/4 max(m.l, 0)) + highlight max(m.h, 0)^24, h the half vector of l and the view
// (0, 0, 1).
template <std::floating_point T>
glm::vec<3, T> radianceClaySphere(const glm::vec<2, T>& uv, const glm::vec<3, T>& base, T highlight) {
    glm::vec<2, T> xy = T(2) * uv - T(1);
    const T radius2 = glm::dot(xy, xy);
    if (radius2 > T(1)) xy /= std::sqrt(radius2);
    const glm::vec<3, T> m(xy, std::sqrt(std::max(T(1) - glm::dot(xy, xy), T(0))));
    const glm::vec<3, T> light(-0.48, 0.6, 0.64);
    const glm::vec<3, T> half = glm::normalize(light + glm::vec<3, T>(0, 0, 1));
    const T diffuse = std::max(glm::dot(m, light), T(0));
    return base * (T(0.25) + T(0.75) * diffuse) + glm::vec<3, T>(highlight * std::pow(std::max(glm::dot(m, half), T(0)), T(24)));
}

// The default convex sphere: warm terracotta clay with a bright highlight.
template <std::floating_point T>
glm::vec<3, T> radianceConvexSphere(const glm::vec<2, T>& uv) {
    return radianceClaySphere(uv, glm::vec<3, T>(0.82, 0.56, 0.4), T(0.3));
}

// The default concave sphere: cooler, darker blue-grey clay with a dim highlight, so that
// hollows read as recessed.
template <std::floating_point T>
glm::vec<3, T> radianceConcaveSphere(const glm::vec<2, T>& uv) {
    return radianceClaySphere(uv, glm::vec<3, T>(0.36, 0.46, 0.62), T(0.1));
}

// The convex sphere's share of the pair: smoothstep(0.3, 0.7, c_t / 2 + 1/2), c_t the curvature
// computed with the transition in place of the enhancement.
template <std::floating_point T>
T radianceSphereTransition(T transitionCurvature) {
    return radianceSmoothstep(T(0.3), T(0.7), transitionCurvature / T(2) + T(0.5));
}

// The grey descriptor: c / 2 + 1/2 - (1 - w), clamped to [0, 1] as a display clamps it.
template <std::floating_point T>
T radianceGreyDescriptor(T c, T silhouetteWeight) {
    return std::clamp(c / T(2) + T(0.5) - (T(1) - silhouetteWeight), T(0), T(1));
}

// The coloured descriptor: pale yellow where |c| < 0.02 (near-flat), else from pale yellow
// towards blue (convex) or red (concave) by 4 |c|: fully coloured at half the weighted range
// |c| <= 0.5, since most curvatures at the finest scale are far below it.
template <std::floating_point T>
glm::vec<3, T> radianceColorDescriptor(T c) {
    const glm::vec<3, T> nearFlat(1.0, 0.95, 0.6), convex(0.1, 0.25, 1.0), concave(1.0, 0.15, 0.1);
    if (std::abs(c) < T(0.02)) return nearFlat;
    const T amount = std::min(T(4) * std::abs(c), T(1));
    return nearFlat + ((c > T(0) ? convex : concave) - nearFlat) * amount;
}

}  // namespace lw
