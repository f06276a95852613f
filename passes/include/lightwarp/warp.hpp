#pragma once
// Light warping math (Vergne et al. 2009, supplemental section 2; docs/warp.md).
// Directions are unit vectors in the local frame {u, v, z} of a pixel, z toward the eye.
// Every function is templated on the scalar so CPU references run in double; the GLSL
// twin is shaders/include/warp.glsl and follows the same operation order.
#include <algorithm>
#include <cmath>
#include <concepts>
#include <numbers>
#include <type_traits>

#include <glm/glm.hpp>

#include "shared_constants.h"

namespace lw {

namespace detail {

// The two terms the warp and its Jacobian are built from, for a unit l that is not the
// antipode (0, 0, -1): onePlusZ = 1 + l_z and scaledRadius = ((k_u l_u)^2 + (k_v l_v)^2) / (1 + l_z),
// i.e. (1 + l_z) times the squared length of the stereographic point scaled by k.
template <std::floating_point T>
struct StereoTerms {
    T onePlusZ;
    T scaledRadius;
};

// Below the equator 1 + l_z is rewritten as (l_u^2 + l_v^2) / (1 - l_z) and the tangential
// part is rescaled by its largest component, so that neither cancellation nor underflow
// turns the ratio into 0/0 as l approaches the antipode.
template <std::floating_point T>
StereoTerms<T> stereoTerms(const glm::vec<3, T>& l, const glm::vec<2, T>& k) {
    if (l.z >= T(0)) {
        const T onePlusZ = T(1) + l.z;
        const T ku = k.x * l.x;
        const T kv = k.y * l.y;
        return {onePlusZ, (ku * ku + kv * kv) / onePlusZ};
    }
    const T m = std::max(std::abs(l.x), std::abs(l.y));
    const T x = l.x / m;
    const T y = l.y / m;
    const T t = x * x + y * y;
    const T kx = k.x * x;
    const T ky = k.y * y;
    const T oneMinusZ = T(1) - l.z;
    return {m * m * t / oneMinusZ, oneMinusZ * (kx * kx + ky * ky) / t};
}

template <std::floating_point T>
bool isAntipode(const glm::vec<3, T>& l) {
    return l.z < T(0) && l.x == T(0) && l.y == T(0);
}

}  // namespace detail

// Stereographic coordinates (a, b) = (l_u, l_v) / (1 + l_z) of a unit l; not finite at the antipode (its image is infinity).
template <std::floating_point T>
glm::vec<2, T> stereographic(const glm::vec<3, T>& l) {
    const detail::StereoTerms<T> terms = detail::stereoTerms(l, glm::vec<2, T>(T(1)));
    return glm::vec<2, T>(l.x, l.y) / terms.onePlusZ;
}

// Unit direction (2a, 2b, 1 - a^2 - b^2) / (1 + a^2 + b^2) with stereographic coordinates ab.
template <std::floating_point T>
glm::vec<3, T> fromStereographic(const glm::vec<2, T>& ab) {
    const T r2 = ab.x * ab.x + ab.y * ab.y;
    return glm::vec<3, T>(T(2) * ab.x, T(2) * ab.y, T(1) - r2) / (T(1) + r2);
}

// W(l): scales the stereographic coordinates of l by lambda (a' = l_u a, b' = l_v b); the antipode is a fixed point.
template <std::floating_point T>
glm::vec<3, T> warp(const glm::vec<3, T>& l, const glm::vec<2, T>& lambda) {
    if (detail::isAntipode(l)) {
        return glm::vec<3, T>(T(0), T(0), T(-1));
    }
    const detail::StereoTerms<T> terms = detail::stereoTerms(l, lambda);
    const T denominator = terms.onePlusZ + terms.scaledRadius;
    return glm::vec<3, T>(T(2) * lambda.x * l.x / denominator, T(2) * lambda.y * l.y / denominator,
                          (terms.onePlusZ - terms.scaledRadius) / denominator);
}

// W^-1(l'): divides the stereographic coordinates of l' by lambda.
template <std::floating_point T>
glm::vec<3, T> unwarp(const glm::vec<3, T>& lPrime, const glm::vec<2, T>& lambda) {
    return warp(lPrime, T(1) / lambda);
}

// J = dl/dl' at l' (seed eq. 8 with the 4 lu^3 lv^3 factor), evaluated as
// 4 / (lu lv ((1 + l'_z) (1 + |ab / lambda|^2))^2), which stays finite up to the antipode;
// at the antipode itself, where the limit depends on the approach direction, it returns
// (lu^2 + lv^2) / 2, the average of those limits (the solid-angle ratio of a vanishing cap).
template <std::floating_point T>
T warpJacobian(const glm::vec<3, T>& lPrime, const glm::vec<2, T>& lambda) {
    if (detail::isAntipode(lPrime)) {
        return (lambda.x * lambda.x + lambda.y * lambda.y) / T(2);
    }
    const detail::StereoTerms<T> terms = detail::stereoTerms(lPrime, T(1) / lambda);
    const T denominator = terms.onePlusZ + terms.scaledRadius;
    return T(4) / (lambda.x * lambda.y * denominator * denominator);
}

// Lambert's phase law: the light a Lambertian sphere reflects toward a distant viewer on z, lit
// by a directional light from the unit direction l (frame with z toward the eye), relative to a
// light at the eye: Phi = (sin a + (pi - a) cos a) / pi, a = the angle between l and z. Written
// with d = pi - a, the angle from -z, as (sin d - d cos d) / pi = (r + d l_z) / pi (r = |l_xy| =
// sin d, l_z = -cos d), which cancels as d -> 0; there
// (r = |l_xy| = sin d < 1/4, l_z < 0) it is the series in r, sum of positive terms
// r^3 / 3 + 2 r^5 / 15 + 8 r^7 / 105 + ... (truncation < 1e-8 relative), which needs no angle:
// GPU atan errs by ~2e-5 relative near 0. Since r + d l_z takes d's error at face value, the
// GLSL twin computes d with its own polynomial (lw_angle, ~2.5e-7). Phi(z) = 1, Phi(-z) = 0,
// decreasing in a (docs/warp.md, "Brightness weight").
template <std::floating_point T>
T lambertPhase(const glm::vec<3, T>& l) {
    const T r = std::sqrt(l.x * l.x + l.y * l.y);
    if (l.z < T(0) && r < T(0.25)) {
        const T r2 = r * r;
        return r * r2 *
               (T(1) / T(3) +
                r2 * (T(2) / T(15) +
                      r2 * (T(8) / T(105) + r2 * (T(16) / T(315) + r2 * (T(128) / T(3465) + r2 * (T(256) / T(9009))))))) /
               std::numbers::pi_v<T>;
    }
    // sin d = r and cos d = -l_z for a unit l: one angle, no sine or cosine.
    return (r + std::atan2(r, -l.z) * l.z) / std::numbers::pi_v<T>;
}

// How a warped light is weighted (docs/warp.md, "Brightness weight").
enum class WarpWeight {
    Brightness = LW_WARP_WEIGHT_BRIGHTNESS,  // Phi(l') / Phi(W^-1(l')): an average (spherical) surface keeps its brightness.
    Jacobian = LW_WARP_WEIGHT_JACOBIAN,      // J = dl/dl': the exact change of variables, (F) == (J).
};

// The brightness weight of light arriving from lPrime that the warped surface sees from
// l = W^-1(lPrime): Phi(lPrime) / Phi(l). Under a uniform isotropic warp, a Lambertian sphere
// then reflects exactly as much of any light as without the warp. 1 where Phi(l) is 0 (l at the
// antipode, which the warp fixes).
template <std::floating_point T>
T brightnessWeight(const glm::vec<3, T>& lPrime, const glm::vec<3, T>& l) {
    const T phase = lambertPhase(l);
    return phase > T(0) ? lambertPhase(lPrime) / phase : T(1);
}

// Orthonormal right-handed frame {u, v, z} of a pixel; toLocal gives (l_u, l_v, l_z).
template <std::floating_point T>
struct BasicLocalFrame {
    glm::vec<3, T> u;
    glm::vec<3, T> v;
    glm::vec<3, T> z;

    // Frame around a unit axis with u chosen by Duff et al. 2017 (continuous except where axis.z changes sign).
    static BasicLocalFrame fromAxis(const glm::vec<3, T>& axis) {
        const T sign = axis.z >= T(0) ? T(1) : T(-1);
        const T a = T(-1) / (sign + axis.z);
        const glm::vec<3, T> u(T(1) + sign * axis.x * axis.x * a, sign * axis.x * axis.y * a, -sign * axis.x);
        return {u, glm::cross(axis, u), axis};
    }

    // Warp frame (docs/warp.md, "Frame"): z = e (unit), u = the image direction (u_image, 0) made
    // orthogonal to z; falls back to fromAxis(e) when u_image is zero or (nearly) parallel to e.
    static BasicLocalFrame fromDirection(const glm::vec<2, T>& uImage, const glm::vec<3, T>& e) {
        const glm::vec<3, T> uPlane(uImage.x, uImage.y, T(0));
        const glm::vec<3, T> uOrthogonal = uPlane - glm::dot(uPlane, e) * e;
        const T lengthSquared = glm::dot(uOrthogonal, uOrthogonal);
        if (!(lengthSquared > T(1e-6) * glm::dot(uPlane, uPlane))) {
            return fromAxis(e);
        }
        const glm::vec<3, T> u = uOrthogonal / std::sqrt(lengthSquared);
        return {u, glm::cross(e, u), e};
    }

    glm::vec<3, T> toLocal(const glm::vec<3, T>& world) const {
        return glm::vec<3, T>(glm::dot(world, u), glm::dot(world, v), glm::dot(world, z));
    }

    glm::vec<3, T> toWorld(const glm::vec<3, T>& local) const { return local.x * u + local.y * v + local.z * z; }
};

using LocalFrame = BasicLocalFrame<float>;
using LocalFrameD = BasicLocalFrame<double>;

// How curvature becomes compression (docs/warp.md, "lambda from curvature").
enum class WarpProfile {
    Compress = LW_PROFILE_COMPRESS,  // lambda = exp(alpha tanh(|c| / c0)) >= 1: every feature compresses.
    Signed = LW_PROFILE_SIGNED,      // lambda = exp(alpha tanh(c / c0)): convex compresses, concave stretches.
};

// lambda for curvature kappa (1/pixel) at analysis scale sigma (pixels), c = kappa max(sigma, 1);
// alpha >= 0 is the strength (0 gives exactly 1), c0 > 0 the curvature sensitivity.
template <std::floating_point T>
T warpLambda(T kappa, std::type_identity_t<T> sigma, std::type_identity_t<T> alpha, std::type_identity_t<T> c0,
             WarpProfile profile) {
    const T c = kappa * std::max(sigma, T(1));
    const T x = profile == WarpProfile::Compress ? std::abs(c) : c;
    // tanh(20) is 1 to double precision; the clamp keeps GPU tanh, often built
    // from exp(2x), away from inf / inf.
    return std::exp(alpha * std::tanh(std::clamp(x / c0, T(-20), T(20))));
}

// (lambda_u, lambda_v) for the principal curvatures (kappa_u, kappa_v), see warpLambda.
template <std::floating_point T>
glm::vec<2, T> warpLambdas(T kappaU, std::type_identity_t<T> kappaV, std::type_identity_t<T> sigma, std::type_identity_t<T> alpha,
                           std::type_identity_t<T> c0, WarpProfile profile) {
    return glm::vec<2, T>(warpLambda(kappaU, sigma, alpha, c0, profile), warpLambda(kappaV, sigma, alpha, c0, profile));
}

}  // namespace lw
