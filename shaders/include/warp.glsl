// Light warping math, GLSL twin of passes/include/lightwarp/warp.hpp (same formulas, same
// operation order; docs/warp.md). Directions are unit vectors in the local frame {u, v, z}
// of a pixel, z toward the eye.
#ifndef LW_WARP_GLSL
#define LW_WARP_GLSL

#include "shared_constants.h"

const float LW_PI = 3.14159265358979323846;

// (1 + l_z, ((k_u l_u)^2 + (k_v l_v)^2) / (1 + l_z)) for a unit l that is not the antipode;
// below the equator 1 + l_z = (l_u^2 + l_v^2) / (1 - l_z) with the tangential part rescaled,
// so neither cancellation nor underflow gives 0/0 near the antipode.
vec2 lw_stereoTerms(vec3 l, vec2 k) {
    if (l.z >= 0.0) {
        float onePlusZ = 1.0 + l.z;
        float ku = k.x * l.x;
        float kv = k.y * l.y;
        return vec2(onePlusZ, (ku * ku + kv * kv) / onePlusZ);
    }
    float m = max(abs(l.x), abs(l.y));
    float x = l.x / m;
    float y = l.y / m;
    float t = x * x + y * y;
    float kx = k.x * x;
    float ky = k.y * y;
    float oneMinusZ = 1.0 - l.z;
    return vec2(m * m * t / oneMinusZ, oneMinusZ * (kx * kx + ky * ky) / t);
}

bool lw_isAntipode(vec3 l) {
    return l.z < 0.0 && l.x == 0.0 && l.y == 0.0;
}

// Stereographic coordinates (l_u, l_v) / (1 + l_z); not finite at the antipode.
vec2 lw_stereographic(vec3 l) {
    return l.xy / lw_stereoTerms(l, vec2(1.0)).x;
}

// Unit direction with stereographic coordinates ab.
vec3 lw_fromStereographic(vec2 ab) {
    float r2 = ab.x * ab.x + ab.y * ab.y;
    return vec3(2.0 * ab.x, 2.0 * ab.y, 1.0 - r2) / (1.0 + r2);
}

// W(l): stereographic coordinates scaled by lambda; the antipode is a fixed point.
vec3 lw_warp(vec3 l, vec2 lambda) {
    if (lw_isAntipode(l)) {
        return vec3(0.0, 0.0, -1.0);
    }
    vec2 terms = lw_stereoTerms(l, lambda);
    float denominator = terms.x + terms.y;
    return vec3(2.0 * lambda.x * l.x / denominator, 2.0 * lambda.y * l.y / denominator,
                (terms.x - terms.y) / denominator);
}

// W^-1(l'): stereographic coordinates divided by lambda.
vec3 lw_unwarp(vec3 lPrime, vec2 lambda) {
    return lw_warp(lPrime, 1.0 / lambda);
}

// J = dl/dl' = 4 / (lu lv ((1 + l'_z) (1 + |ab / lambda|^2))^2); (lu^2 + lv^2) / 2 at the antipode.
float lw_warpJacobian(vec3 lPrime, vec2 lambda) {
    if (lw_isAntipode(lPrime)) {
        return (lambda.x * lambda.x + lambda.y * lambda.y) / 2.0;
    }
    vec2 terms = lw_stereoTerms(lPrime, 1.0 / lambda);
    float denominator = terms.x + terms.y;
    return 4.0 / (lambda.x * lambda.y * denominator * denominator);
}

// atan(y, x) for y >= 0 (not both 0), to ~2.5e-7 relative: an odd minimax polynomial of degree 15
// in min / max of (y, |x|) on [0, 1], then reflected. GLSL's atan is not accurate enough for
// lw_lambertPhase (Mesa's errs by ~2e-5 relative, which r + d l_z turns into up to 3e-4).
float lw_angle(float y, float x) {
    const float ax = abs(x);
    const float t = min(y, ax) / max(y, ax);
    const float u = t * t;
    float p = -0.004693274851888418;
    p = p * u + 0.024252399802207947;
    p = p * u - 0.05948638916015625;
    p = p * u + 0.09914292395114899;
    p = p * u - 0.14019480347633362;
    p = p * u + 0.19969724118709564;
    p = p * u - 0.33331990242004395;
    p = p * u + 0.9999998807907104;
    p *= t;
    p = y > ax ? LW_PI / 2.0 - p : p;
    return x < 0.0 ? LW_PI - p : p;
}

// Lambert's phase law Phi(l) (lw::lambertPhase): (sin d - d cos d) / pi with d the angle from -z,
// i.e. (r + d l_z) / pi with r = |l.xy| = sin d and l_z = -cos d; near -z (r < 1/4) its series in
// r, which needs no angle.
float lw_lambertPhase(vec3 l) {
    const float r = length(l.xy);
    if (l.z < 0.0 && r < 0.25) {
        const float r2 = r * r;
        return r * r2 *
               (1.0 / 3.0 +
                r2 * (2.0 / 15.0 + r2 * (8.0 / 105.0 + r2 * (16.0 / 315.0 + r2 * (128.0 / 3465.0 + r2 * (256.0 / 9009.0)))))) /
               LW_PI;
    }
    return (r + lw_angle(r, -l.z) * l.z) / LW_PI;
}

// Phi(l') / Phi(l) for light from l' seen from l = W^-1(l') (lw::brightnessWeight); 1 where Phi(l) is 0.
float lw_brightnessWeight(vec3 lPrime, vec3 l) {
    const float phase = lw_lambertPhase(l);
    return phase > 0.0 ? lw_lambertPhase(lPrime) / phase : 1.0;
}

// Frame (columns u, v, z) around a unit axis, u by Duff et al. 2017.
mat3 lw_frameFromAxis(vec3 axis) {
    float sign = axis.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (sign + axis.z);
    vec3 u = vec3(1.0 + sign * axis.x * axis.x * a, sign * axis.x * axis.y * a, -sign * axis.x);
    return mat3(u, cross(axis, u), axis);
}

// Warp frame (columns u, v, z): z = e, u = (uImage, 0) made orthogonal to z; lw_frameFromAxis(e)
// when uImage is zero or nearly parallel to e. toLocal: transpose(F) * w, toWorld: F * l.
mat3 lw_localFrame(vec2 uImage, vec3 e) {
    vec3 uPlane = vec3(uImage, 0.0);
    vec3 uOrthogonal = uPlane - dot(uPlane, e) * e;
    float lengthSquared = dot(uOrthogonal, uOrthogonal);
    if (!(lengthSquared > 1e-6 * dot(uPlane, uPlane))) {
        return lw_frameFromAxis(e);
    }
    vec3 u = uOrthogonal / sqrt(lengthSquared);
    return mat3(u, cross(e, u), e);
}

// lambda = exp(alpha tanh(x / c0)) with c = kappa max(sigma, 1), x = |c| (compress) or c (signed).
float lw_warpLambda(float kappa, float sigma, float alpha, float c0, int profile) {
    float c = kappa * max(sigma, 1.0);
    float x = profile == LW_PROFILE_COMPRESS ? abs(c) : c;
    // Same clamp as the C++ twin: some GPU tanh are built from exp(2x) and overflow.
    return exp(alpha * tanh(clamp(x / c0, -20.0, 20.0)));
}

// (lambda_u, lambda_v) for the principal curvatures (kappa_u, kappa_v).
vec2 lw_warpLambdas(float kappaU, float kappaV, float sigma, float alpha, float c0, int profile) {
    return vec2(lw_warpLambda(kappaU, sigma, alpha, c0, profile), lw_warpLambda(kappaV, sigma, alpha, c0, profile));
}

#endif  // LW_WARP_GLSL
