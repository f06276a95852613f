#version 450
// Evaluates every function of warp.glsl and shading.glsl on one input case per invocation,
// for comparison with the C++ twins (tests/test_warp_glsl.cpp holds the layout).
#include "include/shading.glsl"

layout(local_size_x = 64) in;

struct WarpCase {
    vec4 directionExponent;  // l (also used as l'), Phong exponent
    vec4 lambdaKappa;        // lambda_u, lambda_v, kappa_u, kappa_v
    vec4 lambdaParams;       // sigma, alpha, c0, albedo
    vec4 eye;                // e, unused
    vec4 imageDirectionAb;   // u_image, stereographic point ab
    vec4 uvXi;               // equirectangular uv, unused
    uvec4 pixelSeedIndex;    // pixel, seed, sample index
    ivec4 profileBands;      // warp profile, toon bands, unused
};

const uint VALUES_PER_CASE = 14u;

layout(set = 0, binding = 0) readonly buffer Cases { WarpCase cases[]; } inputs;
layout(set = 0, binding = 1) writeonly buffer Values { vec4 values[]; } outputs;
layout(set = 0, binding = 2) writeonly buffer Words { uvec4 words[]; } sequence;

layout(push_constant) uniform Params {
    uint count;
} params;

void main() {
    const uint i = gl_GlobalInvocationID.x;
    if (i >= params.count) return;
    const WarpCase c = inputs.cases[i];
    const vec3 l = c.directionExponent.xyz;
    const float exponent = c.directionExponent.w;
    const vec2 lambda = c.lambdaKappa.xy;
    const vec3 e = c.eye.xyz;
    const uint base = i * VALUES_PER_CASE;

    outputs.values[base + 0u] = vec4(lw_warp(l, lambda), lw_warpJacobian(l, lambda));
    outputs.values[base + 1u] = vec4(lw_unwarp(l, lambda),
                                     lw_warpLambda(c.lambdaKappa.z, c.lambdaParams.x, c.lambdaParams.y,
                                                   c.lambdaParams.z, c.profileBands.x));
    const vec2 lambdas = lw_warpLambdas(c.lambdaKappa.z, c.lambdaKappa.w, c.lambdaParams.x, c.lambdaParams.y,
                                        c.lambdaParams.z, c.profileBands.x);
    outputs.values[base + 2u] = vec4(lw_stereographic(l), lambdas);
    outputs.values[base + 3u] = vec4(lw_fromStereographic(c.imageDirectionAb.zw), lw_toonResponse(l.z, c.profileBands.y));
    const mat3 frame = lw_localFrame(c.imageDirectionAb.xy, e);
    outputs.values[base + 4u] = vec4(frame[0], 0.0);
    outputs.values[base + 5u] = vec4(frame[1], 0.0);
    outputs.values[base + 6u] = vec4(frame[2], 0.0);

    const uvec2 scramble = lw_pixelScramble(c.pixelSeedIndex.xy, c.pixelSeedIndex.z);
    const vec2 xi = lw_samplePoint(c.pixelSeedIndex.w, scramble);
    sequence.words[i] = uvec4(scramble, floatBitsToUint(xi));
    const lw_DirectionSample cosine = lw_sampleCosineHemisphere(e, xi);
    const lw_DirectionSample phong = lw_samplePhongLobe(e, exponent, xi);
    outputs.values[base + 7u] = vec4(cosine.direction, cosine.pdf);
    outputs.values[base + 8u] = vec4(phong.direction, phong.pdf);

    outputs.values[base + 9u] = vec4(lw_latLongUv(l), lw_latLongJacobian(c.uvXi.y), 0.0);
    outputs.values[base + 10u] = vec4(lw_latLongDirection(c.uvXi.xy), lw_cosineHemispherePdf(e, l));
    outputs.values[base + 11u] = vec4(lw_mirror(l, e), lw_phongLobePdf(e, exponent, l));
    outputs.values[base + 12u] = vec4(lw_phongBrdf(vec3(c.lambdaParams.w), exponent, e, l),
                                      lw_lambertBrdf(vec3(c.lambdaParams.w)).x);
    outputs.values[base + 13u] = vec4(lw_lambertPhase(l), lw_brightnessWeight(l, lw_unwarp(l, lambda)), 0.0, 0.0);
}
