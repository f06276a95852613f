#pragma once
// BRDFs, direction sampling and the per-pixel sample sequence shared by the warped-lighting
// and Shade nodes (docs/warp.md). GLSL twin: shaders/include/shading.glsl. All directions are
// unit vectors pointing away from the surface.
#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <numbers>

#include <glm/glm.hpp>

#include "lightwarp/warp.hpp"

namespace lw {

// Lambert BRDF: albedo / pi.
template <std::floating_point T>
glm::vec<3, T> lambertBrdf(const glm::vec<3, T>& albedo) {
    return albedo / std::numbers::pi_v<T>;
}

// Mirror of d about the normal n: 2 (n.d) n - d (the reflection direction for d = e).
template <std::floating_point T>
glm::vec<3, T> mirror(const glm::vec<3, T>& d, const glm::vec<3, T>& n) {
    return T(2) * glm::dot(n, d) * n - d;
}

// The Phong lobe over its peak, (r.l)^n where r.l > 0, else 0, around the mirror direction r.
template <std::floating_point T>
T phongLobe(T exponent, const glm::vec<3, T>& mirrorDirection, const glm::vec<3, T>& l) {
    // The test, not max(c, 0), keeps exponent 0 at zero beyond the lobe's hemisphere (pow(0, 0) = 1).
    const T cosToMirror = glm::dot(mirrorDirection, l);
    return cosToMirror > T(0) ? std::pow(cosToMirror, exponent) : T(0);
}

// Normalized Phong BRDF albedoSpec (n + 2) / (2 pi) phongLobe(n, r, l).
template <std::floating_point T>
glm::vec<3, T> phongBrdf(const glm::vec<3, T>& albedoSpec, T exponent, const glm::vec<3, T>& mirrorDirection,
                         const glm::vec<3, T>& l) {
    return albedoSpec * ((exponent + T(2)) / (T(2) * std::numbers::pi_v<T>)*phongLobe(exponent, mirrorDirection, l));
}

// Toon replacement for the cosine n.l: ceil(bands clamp(n.l, 0, 1)) / bands, i.e. 0 when unlit and
// `bands` lit levels 1/bands .. 1; toon shading uses albedo / pi times this response.
template <std::floating_point T>
T toonResponse(T cosTheta, int bands) {
    const T count = T(bands);
    return std::ceil(count * std::clamp(cosTheta, T(0), T(1))) / count;
}

// Equirectangular uv of direction d (y up): u = atan2(d.x, -d.z) / (2 pi) + 1/2 (u = 1/2 looks
// down -z), v = acos(d.y) / pi (v = 0 is straight up). v is evaluated as
// atan2(|d.xz|, d.y) / pi: well conditioned at the poles, and GPU acos can be far less accurate.
template <std::floating_point T>
glm::vec<2, T> latLongUv(const glm::vec<3, T>& d) {
    const T pi = std::numbers::pi_v<T>;
    const T horizontal = std::sqrt(d.x * d.x + d.z * d.z);
    return glm::vec<2, T>(std::atan2(d.x, -d.z) / (T(2) * pi) + T(0.5), std::atan2(horizontal, d.y) / pi);
}

// Unit direction at equirectangular uv, the inverse of latLongUv.
template <std::floating_point T>
glm::vec<3, T> latLongDirection(const glm::vec<2, T>& uv) {
    const T pi = std::numbers::pi_v<T>;
    const T phi = (uv.x - T(0.5)) * T(2) * pi;
    const T theta = uv.y * pi;
    const T sinTheta = std::sin(theta);
    return glm::vec<3, T>(sinTheta * std::sin(phi), std::cos(theta), -sinTheta * std::cos(phi));
}

// Solid angle per unit uv area of the equirectangular map, 2 pi^2 sin(pi v) (uv pdf -> solid-angle pdf).
template <std::floating_point T>
T latLongJacobian(T v) {
    const T pi = std::numbers::pi_v<T>;
    return T(2) * pi * pi * std::sin(pi * v);
}

template <std::floating_point T>
struct DirectionSample {
    glm::vec<3, T> direction;
    T pdf;  // per unit solid angle
};

// pdf of sampleCosineHemisphere: max(n.l, 0) / pi.
template <std::floating_point T>
T cosineHemispherePdf(const glm::vec<3, T>& n, const glm::vec<3, T>& l) {
    return std::max(glm::dot(n, l), T(0)) / std::numbers::pi_v<T>;
}

// Cosine-weighted direction around n from a uniform xi in [0, 1)^2 (Malley: disk radius sqrt(xi.x)).
template <std::floating_point T>
DirectionSample<T> sampleCosineHemisphere(const glm::vec<3, T>& n, const glm::vec<2, T>& xi) {
    const T radius = std::sqrt(xi.x);
    const T phi = T(2) * std::numbers::pi_v<T> * xi.y;
    const T cosTheta = std::sqrt(T(1) - xi.x);
    const glm::vec<3, T> local(radius * std::cos(phi), radius * std::sin(phi), cosTheta);
    return {BasicLocalFrame<T>::fromAxis(n).toWorld(local), cosTheta / std::numbers::pi_v<T>};
}

namespace detail {

template <std::floating_point T>
T phongLobeDensity(T cosAlpha, T exponent) {
    return (exponent + T(1)) / (T(2) * std::numbers::pi_v<T>)*std::pow(cosAlpha, exponent);
}

}  // namespace detail

// pdf of samplePhongLobe: (n + 1) / (2 pi) (axis.l)^n where axis.l > 0, else 0.
template <std::floating_point T>
T phongLobePdf(const glm::vec<3, T>& axis, T exponent, const glm::vec<3, T>& l) {
    const T cosAlpha = glm::dot(axis, l);
    return cosAlpha > T(0) ? detail::phongLobeDensity(cosAlpha, exponent) : T(0);
}

// Direction distributed as cos^n of its angle to axis, from a uniform xi in [0, 1)^2; using
// 1 - xi.x keeps cos > 0, so no sample has pdf 0.
template <std::floating_point T>
DirectionSample<T> samplePhongLobe(const glm::vec<3, T>& axis, T exponent, const glm::vec<2, T>& xi) {
    const T cosAlpha = std::pow(T(1) - xi.x, T(1) / (exponent + T(1)));
    const T sinAlpha = std::sqrt(std::max(T(1) - cosAlpha * cosAlpha, T(0)));
    const T phi = T(2) * std::numbers::pi_v<T> * xi.y;
    const glm::vec<3, T> local(sinAlpha * std::cos(phi), sinAlpha * std::sin(phi), cosAlpha);
    return {BasicLocalFrame<T>::fromAxis(axis).toWorld(local), detail::phongLobeDensity(cosAlpha, exponent)};
}

// PCG hash (Jarzynski and Olano 2020, "Hash Functions for GPU Rendering"), integer-only.
inline std::uint32_t pcgHash(std::uint32_t value) {
    const std::uint32_t state = value * 747796405u + 2891336453u;
    const std::uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// Per-pixel scramble of the sample sequence: two hashed words from the pixel and a seed
// (for example the frame index).
inline glm::uvec2 pixelScramble(glm::uvec2 pixel, std::uint32_t seed) {
    const std::uint32_t hash = pcgHash(pixel.x + pcgHash(pixel.y + pcgHash(seed)));
    return glm::uvec2(hash, pcgHash(hash));
}

namespace detail {

inline std::uint32_t reverseBits(std::uint32_t x) {
    x = ((x >> 1u) & 0x55555555u) | ((x & 0x55555555u) << 1u);
    x = ((x >> 2u) & 0x33333333u) | ((x & 0x33333333u) << 2u);
    x = ((x >> 4u) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4u);
    x = ((x >> 8u) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8u);
    return (x >> 16u) | (x << 16u);
}

// Second Sobol' dimension (Kollig and Keller 2002), as a 32-bit fraction.
inline std::uint32_t sobol2(std::uint32_t index) {
    std::uint32_t result = 0;
    for (std::uint32_t direction = 1u << 31u; index != 0u; index >>= 1u, direction ^= direction >> 1u) {
        if ((index & 1u) != 0u) {
            result ^= direction;
        }
    }
    return result;
}

// The top 24 bits of a 32-bit fraction as a float in [0, 1): exact, hence identical on any device.
inline float unitFloat(std::uint32_t bits) { return float(bits >> 8u) * 5.9604644775390625e-8f; }

}  // namespace detail

// Point `index` of the first two Sobol' dimensions (van der Corput, Sobol' 2), digitally shifted
// (XOR) by the pixel scramble: the base-2 Cranley-Patterson rotation, which keeps every
// power-of-two prefix a (0, m, 2)-net, i.e. stratified in every elementary box shape.
inline glm::vec2 samplePoint(std::uint32_t index, glm::uvec2 scramble) {
    return glm::vec2(detail::unitFloat(detail::reverseBits(index) ^ scramble.x),
                     detail::unitFloat(detail::sobol2(index) ^ scramble.y));
}

}  // namespace lw
