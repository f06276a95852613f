// BRDFs, direction sampling and the per-pixel sample sequence, GLSL twin of
// passes/include/lightwarp/shading.hpp (docs/warp.md). Directions point away from the surface.
#ifndef LW_SHADING_GLSL
#define LW_SHADING_GLSL

#include "warp.glsl"

// Lambert BRDF: albedo / pi.
vec3 lw_lambertBrdf(vec3 albedo) {
    return albedo / LW_PI;
}

// Mirror of d about the normal n: 2 (n.d) n - d.
vec3 lw_mirror(vec3 d, vec3 n) {
    return 2.0 * dot(n, d) * n - d;
}

// The Phong lobe over its peak, (r.l)^n where r.l > 0, else 0, around the mirror direction r.
float lw_phongLobe(float exponent, vec3 mirrorDirection, vec3 l) {
    // The test keeps exponent 0 at zero beyond the lobe's hemisphere; pow(0, 0) is undefined in GLSL.
    float cosToMirror = dot(mirrorDirection, l);
    return cosToMirror > 0.0 ? pow(cosToMirror, exponent) : 0.0;
}

// Normalized Phong BRDF albedoSpec (n + 2) / (2 pi) lw_phongLobe(n, r, l).
vec3 lw_phongBrdf(vec3 albedoSpec, float exponent, vec3 mirrorDirection, vec3 l) {
    return albedoSpec * ((exponent + 2.0) / (2.0 * LW_PI) * lw_phongLobe(exponent, mirrorDirection, l));
}

// Toon replacement for the cosine n.l: ceil(bands clamp(n.l, 0, 1)) / bands.
float lw_toonResponse(float cosTheta, int bands) {
    float count = float(bands);
    return ceil(count * clamp(cosTheta, 0.0, 1.0)) / count;
}

// Equirectangular uv of d (y up): u = atan(d.x, -d.z) / (2 pi) + 1/2, v = acos(d.y) / pi,
// v evaluated as atan(|d.xz|, d.y) / pi (Mesa's acos is off by ~5e-5).
vec2 lw_latLongUv(vec3 d) {
    float horizontal = sqrt(d.x * d.x + d.z * d.z);
    return vec2(atan(d.x, -d.z) / (2.0 * LW_PI) + 0.5, atan(horizontal, d.y) / LW_PI);
}

// Unit direction at equirectangular uv, the inverse of lw_latLongUv.
vec3 lw_latLongDirection(vec2 uv) {
    float phi = (uv.x - 0.5) * 2.0 * LW_PI;
    float theta = uv.y * LW_PI;
    float sinTheta = sin(theta);
    return vec3(sinTheta * sin(phi), cos(theta), -sinTheta * cos(phi));
}

// Solid angle per unit uv area of the equirectangular map, 2 pi^2 sin(pi v).
float lw_latLongJacobian(float v) {
    return 2.0 * LW_PI * LW_PI * sin(LW_PI * v);
}

struct lw_DirectionSample {
    vec3 direction;
    float pdf;  // per unit solid angle
};

// pdf of lw_sampleCosineHemisphere: max(n.l, 0) / pi.
float lw_cosineHemispherePdf(vec3 n, vec3 l) {
    return max(dot(n, l), 0.0) / LW_PI;
}

// Cosine-weighted direction around n from a uniform xi in [0, 1)^2.
lw_DirectionSample lw_sampleCosineHemisphere(vec3 n, vec2 xi) {
    float radius = sqrt(xi.x);
    float phi = 2.0 * LW_PI * xi.y;
    float cosTheta = sqrt(1.0 - xi.x);
    vec3 local = vec3(radius * cos(phi), radius * sin(phi), cosTheta);
    return lw_DirectionSample(lw_frameFromAxis(n) * local, cosTheta / LW_PI);
}

float lw_phongLobeDensity(float cosAlpha, float exponent) {
    return (exponent + 1.0) / (2.0 * LW_PI) * pow(cosAlpha, exponent);
}

// pdf of lw_samplePhongLobe: (n + 1) / (2 pi) (axis.l)^n where axis.l > 0, else 0.
float lw_phongLobePdf(vec3 axis, float exponent, vec3 l) {
    float cosAlpha = dot(axis, l);
    return cosAlpha > 0.0 ? lw_phongLobeDensity(cosAlpha, exponent) : 0.0;
}

// Direction distributed as cos^n of its angle to axis, from a uniform xi in [0, 1)^2.
lw_DirectionSample lw_samplePhongLobe(vec3 axis, float exponent, vec2 xi) {
    float cosAlpha = pow(1.0 - xi.x, 1.0 / (exponent + 1.0));
    float sinAlpha = sqrt(max(1.0 - cosAlpha * cosAlpha, 0.0));
    float phi = 2.0 * LW_PI * xi.y;
    vec3 local = vec3(sinAlpha * cos(phi), sinAlpha * sin(phi), cosAlpha);
    return lw_DirectionSample(lw_frameFromAxis(axis) * local, lw_phongLobeDensity(cosAlpha, exponent));
}

// PCG hash (Jarzynski and Olano 2020), integer-only: bit-identical to lw::pcgHash.
uint lw_pcgHash(uint value) {
    uint state = value * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// Per-pixel scramble of the sample sequence from the pixel and a seed (e.g. the frame index).
uvec2 lw_pixelScramble(uvec2 pixel, uint seed) {
    uint hash = lw_pcgHash(pixel.x + lw_pcgHash(pixel.y + lw_pcgHash(seed)));
    return uvec2(hash, lw_pcgHash(hash));
}

// Second Sobol' dimension (Kollig and Keller 2002), as a 32-bit fraction.
uint lw_sobol2(uint index) {
    uint result = 0u;
    for (uint direction = 1u << 31u; index != 0u; index >>= 1u, direction ^= direction >> 1u) {
        if ((index & 1u) != 0u) {
            result ^= direction;
        }
    }
    return result;
}

// Top 24 bits of a 32-bit fraction as a float in [0, 1); exact.
float lw_unitFloat(uint bits) {
    return float(bits >> 8u) * 5.9604644775390625e-8;
}

// Point `index` of (van der Corput, Sobol' 2), XOR-scrambled per pixel: bit-identical to lw::samplePoint.
vec2 lw_samplePoint(uint index, uvec2 scramble) {
    return vec2(lw_unitFloat(bitfieldReverse(index) ^ scramble.x), lw_unitFloat(lw_sobol2(index) ^ scramble.y));
}

#endif  // LW_SHADING_GLSL
