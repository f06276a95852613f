// Per-pixel reflected radiance with light warping, GLSL twin of
// passes/reference/include/lightwarp/reference/lighting.hpp (docs/lighting.md): same formulas, same
// order of operations and branches. Used by shaders/lighting.comp, which serves both the
// Shade and the WarpedLighting nodes. Directions are view-space unit vectors pointing away
// from the surface. The including shader enables GL_EXT_control_flow_attributes.
#ifndef LW_LIGHTING_GLSL
#define LW_LIGHTING_GLSL

#include "radiance_scaling.glsl"
#include "shading.glsl"
#include "shared_constants.h"
#include "view.glsl"

// 1: every direction's reflected light is radiance-scaled (lw_scaled); the including shader
// may define it (lighting.comp's variant for `scaling` > 0).
#ifndef LW_SCALING
#define LW_SCALING 0
#endif

// std430 twin of lw::GpuLight: `vector` is the unit direction toward a directional light or
// the view-space position of a point light; `radiance` is the irradiance it delivers at
// normal incidence (directional) or its intensity, divided by the squared distance (point);
// `spread` the mean squared angular distance of the source's directions (lw::GpuLight).
struct LwLight {
    vec3 vector;
    int type;
    vec3 radiance;
    float spread;
};

struct LwMaterial {
    int kind;
    float exponent;  // glossy
    int bands;       // toon
};

struct LwSurface {
    vec3 p;         // view-space position
    vec3 n;         // unit normal
    vec3 e;         // unit vector to the eye
    vec3 r;         // mirror direction of e about n
    vec3 albedo;
    mat3 frame;     // warp frame (u, v, z = e)
    vec2 lambda;    // (1, 1) exactly: no warp
    bool warped;    // lambda != (1, 1)
    int weight;     // LW_WARP_WEIGHT_*: how a warped light is weighted (docs/warp.md)
    float scalingDecay;  // e^-beta of the radiance scaling (LW_SCALING), beta its curvature; 1: none
};

// The warp applies only when some lambda differs from 1, so that lambda == (1, 1) (alpha = 0,
// zero curvature, warping off) runs exactly the unwarped arithmetic.
LwSurface lw_makeSurface(LwView view, ivec2 pixel, float depth, vec3 normal, vec3 albedo, bool warpOn, vec4 curvature,
                         float sigma, float alpha, float c0, int profile, int weight) {
    LwSurface s;
    s.p = lw_viewPosition(view, pixel, depth);
    s.e = lw_toEye(view, pixel, depth);
    const float lengthSquared = dot(normal, normal);
    s.n = lengthSquared > 0.0 ? normal * inversesqrt(lengthSquared) : s.e;
    s.r = lw_mirror(s.e, s.n);
    s.albedo = albedo;
    s.lambda = vec2(1.0);
    s.frame = mat3(1.0);
    if (warpOn) {
        s.lambda = lw_warpLambdas(curvature.x, curvature.y, sigma, alpha, c0, profile);
        s.frame = lw_localFrame(curvature.zw, s.e);
    }
    s.warped = s.lambda != vec2(1.0);
    s.weight = weight;
    s.scalingDecay = 1.0;
    return s;
}

// Radiance scaling per direction (I3D 2010's "versatile" form, docs/lighting.md "Radiance
// scaling per light"): `value`, light reflected from one direction, times sigma(shading, beta),
// `shading` that direction's shading value in [0, 1] (the material's response over its peak).
// Without LW_SCALING, `value` itself.
vec3 lw_scaled(LwSurface s, vec3 value, float shading) {
#if LW_SCALING
    return value * lw_radianceScalingFunctionOfDecay(shading, s.scalingDecay);
#else
    return value;
#endif
}

// rho(e, l) times the cosine response for direction l: the cosine <n.l> for Lambert and
// glossy (normalized Phong around r), the quantized toon response, 0 for the mirror (a delta
// BRDF reflects nothing from other delta directions); radiance-scaled (lw_scaled) with the
// shading value max(n.l, 0) for Lambert, the toon response, the Phong lobe (r.l)^n for glossy.
vec3 lw_reflectance(LwSurface s, LwMaterial m, vec3 l) {
    const float cosTheta = dot(s.n, l);
    if (m.kind == LW_MATERIAL_TOON) {
        const float toon = lw_toonResponse(cosTheta, m.bands);
        return lw_scaled(s, lw_lambertBrdf(s.albedo) * toon, toon);
    }
    if (m.kind == LW_MATERIAL_MIRROR) return vec3(0.0);
    const float response = max(cosTheta, 0.0);
    if (m.kind == LW_MATERIAL_GLOSSY)
        return lw_scaled(s, lw_phongBrdf(s.albedo, m.exponent, s.r, l) * response, lw_phongLobe(m.exponent, s.r, l));
    return lw_scaled(s, lw_lambertBrdf(s.albedo) * response, response);
}

// lw::reference::widenedExponent: the Phong exponent that weighs a source of mean squared angular spread
// `spread` as the exponent-n lobe weighs the whole source, n / (1 + n spread / 2).
float lw_widenedExponent(float exponent, float spread) {
    return exponent / (1.0 + 0.5 * exponent * spread);
}

// The (J) form for light arriving from l: rho(e, W^-1(l)) <n . W^-1(l)> times the warp's weight,
// J(l) (exact) or the brightness weight Phi(l) / Phi(W^-1(l)) (docs/warp.md); a glossy lobe weighs
// a source of `spread` around l with lw_widenedExponent(n, spread J(l)), and `share` is then that
// lobe's value at W^-1(l) over its peak (else 0), which decides whether a light is refined
// (lighting.comp's lw_lights).
vec3 lw_warpedReflectance(LwSurface s, LwMaterial m, vec3 l, float spread, out float share) {
    LwMaterial widened = m;
    const bool widen = m.kind == LW_MATERIAL_GLOSSY && spread > 0.0;
    share = 0.0;
    vec3 seenFrom = l;
    float weight = 1.0;
    if (s.warped) {
        const vec3 local = transpose(s.frame) * l;
        const vec3 unwarped = lw_unwarp(local, s.lambda);
        const float jacobian = widen || s.weight == LW_WARP_WEIGHT_JACOBIAN ? lw_warpJacobian(local, s.lambda) : 1.0;
        weight = s.weight == LW_WARP_WEIGHT_JACOBIAN ? jacobian : lw_brightnessWeight(local, unwarped);
        seenFrom = s.frame * unwarped;
        spread *= jacobian;
    }
    if (widen) {
        widened.exponent = lw_widenedExponent(m.exponent, spread);
        const float cosToMirror = dot(s.r, seenFrom);
        share = cosToMirror > 0.0 ? pow(cosToMirror, widened.exponent) : 0.0;
    }
    return lw_reflectance(s, widened, seenFrom) * weight;  // weight 1 unwarped: the same bits
}

vec3 lw_warpedReflectance(LwSurface s, LwMaterial m, vec3 l, float spread) {
    float share;
    return lw_warpedReflectance(s, m, l, spread, share);
}

// Radiance scale of a delta light at p and the unit direction toward it (0 for a point
// light at p itself).
vec3 lw_lightIrradiance(LwLight light, vec3 p, out vec3 l) {
    if (light.type == LW_LIGHT_POINT) {
        const vec3 d = light.vector - p;
        const float distanceSquared = dot(d, d);
        if (!(distanceSquared > 0.0)) {
            l = vec3(0.0, 0.0, 1.0);
            return vec3(0.0);
        }
        l = d * inversesqrt(distanceSquared);
        return light.radiance / distanceSquared;
    }
    l = light.vector;
    return light.radiance;
}

// W(d) for a view-space d, with dl/dl' at the warped direction (1 when not warped).
vec3 lw_warpDirection(LwSurface s, vec3 d, out float jacobian) {
    jacobian = 1.0;
    if (!s.warped) return d;
    const vec3 warped = lw_warp(transpose(s.frame) * d, s.lambda);
    jacobian = lw_warpJacobian(warped, s.lambda);
    return s.frame * warped;
}

// W^-1(d) for a view-space d, with dl/dl' at d (1 when not warped).
vec3 lw_unwarpDirection(LwSurface s, vec3 d, out float jacobian) {
    jacobian = 1.0;
    if (!s.warped) return d;
    const vec3 local = transpose(s.frame) * d;
    jacobian = lw_warpJacobian(local, s.lambda);
    return s.frame * lw_unwarp(local, s.lambda);
}

// The factor the warp's weight puts on the (F) integrand rho <n.l> L_i(W(l)) at a direction l
// whose lookup is W(l) (view space), J = dl/dl' at W(l): 1 for the exact weight (the (F) form
// is the exact integral), P(W(l)) / J(W(l)) with P(l') = Phi(l') / Phi(W^-1(l')) for the
// brightness weight, which makes every estimator of (F) estimate the brightness-weighted (J)
// integral (docs/warp.md).
float lw_forwardWeight(LwSurface s, vec3 l, vec3 lookup, float jacobian) {
    if (!s.warped || s.weight == LW_WARP_WEIGHT_JACOBIAN) return 1.0;
    const mat3 toLocal = transpose(s.frame);
    return lw_brightnessWeight(toLocal * lookup, toLocal * l) / jacobian;
}

// A direction from the BRDF lobe (cosine around n for Lambert, the Phong lobe around r for
// glossy, uniform over the hemisphere for toon: its response stays 1 / bands as n.l -> 0, so over
// the cosine density it is unbounded, over the uniform one at most 2 pi) and its density;
// lw_brdfPdf is that density at any l.
lw_DirectionSample lw_sampleBrdf(LwSurface s, LwMaterial m, vec2 xi) {
    if (m.kind == LW_MATERIAL_GLOSSY) return lw_samplePhongLobe(s.r, m.exponent, xi);
    return m.kind == LW_MATERIAL_TOON ? lw_samplePhongLobe(s.n, 0.0, xi) : lw_sampleCosineHemisphere(s.n, xi);
}

float lw_brdfPdf(LwSurface s, LwMaterial m, vec3 l) {
    if (m.kind == LW_MATERIAL_GLOSSY) return lw_phongLobePdf(s.r, m.exponent, l);
    return m.kind == LW_MATERIAL_TOON ? lw_phongLobePdf(s.n, 0.0, l) : lw_cosineHemispherePdf(s.n, l);
}

// Filtered importance sampling (Colbert and Krivanek 2007) with the footprint of a sample
// taken literally: a sample of pdf `pdf` (per sr) out of N covers Omega_s = 1 / (N pdf); the
// warp maps it to Omega_s / J at the lookup; a texel of level 0 covers on average
// Omega_t = 4 pi / (w h). lod = 0.5 log2(Omega_s / (J Omega_t)) = 0.5 (lodBase - log2(pdf J))
// with lodBase = log2(w h / (4 pi N)), clamped to the mip chain [0, levels - 1].
float lw_environmentLodBase(ivec2 size, int count) {
    return log2(float(size.x) * float(size.y) / (4.0 * LW_PI * float(count)));
}

float lw_environmentLod(float lodBase, float pdf, float jacobian, int levels) {
    return clamp(0.5 * (lodBase - log2(pdf * jacobian)), 0.0, float(levels - 1));
}

vec3 lw_environment(sampler2D environment, mat3 viewToWorld, vec3 d, float lod) {
    return textureLod(environment, lw_latLongUv(viewToWorld * d), lod).rgb;
}

// Where the lit_sphere material reads its picture (row 0 at the top): at m = +-normalize(W(r) + e),
// the normal that mirrors e to the warped mirror direction W(r), on n's side of the eye: exactly n
// when unwarped (r + e = 2 (n.e) n, so the sign is that of n.e), uv = m.xy / 2 + 1/2 (image
// coordinates). Where W(r) is -e (n.e = 0 unwarped: no such normal), n.
vec2 lw_litSphereUv(LwSurface s) {
    float jacobian;
    const vec3 halfway = lw_warpDirection(s, s.r, jacobian) + s.e;
    const vec3 m = dot(halfway, halfway) > 1e-12 ? (dot(s.n, s.e) < 0.0 ? -1.0 : 1.0) * normalize(halfway) : s.n;
    return vec2(0.5 + 0.5 * m.x, 0.5 - 0.5 * m.y);
}

// What the lit_sphere material reflects of its picture's colour there: albedo times it,
// radiance-scaled with MeshLab's lit-sphere shading value, the colour's length.
vec3 lw_litSphereRadiance(vec3 colour, LwSurface s) {
    return lw_scaled(s, s.albedo * colour, length(colour));
}

// The (F) form, L' = Integral rho(e, l) <n.l> L_i(W(l)) dl, estimated with `count` directions
// from the BRDF lobe (lw_sampleBrdf), point i = lw_samplePoint(block count + i, scramble); the
// mirror takes its one direction, L_i(W(r)) at lod 0. Frame `block` of an accumulation filters for the (block + 1) count samples
// the mean holds by then, so that the filter's blur fades as frames accumulate.
vec3 lw_forwardEnvironment(LwSurface s, LwMaterial m, sampler2D environment, mat3 viewToWorld, int count,
                           uvec2 scramble, uint block) {
    float jacobian;
    if (m.kind == LW_MATERIAL_MIRROR) {  // its one direction, at the lobe's peak: shading value 1
        return lw_scaled(s, s.albedo * lw_environment(environment, viewToWorld, lw_warpDirection(s, s.r, jacobian), 0.0), 1.0);
    }
    const int levels = textureQueryLevels(environment);
    const float lodBase = lw_environmentLodBase(textureSize(environment, 0), count * int(block + 1u));
    const uint first = block * uint(count);
    vec3 sum = vec3(0.0);
    [[dont_unroll]] for (int i = 0; i < count; ++i) {
        const lw_DirectionSample smp = lw_sampleBrdf(s, m, lw_samplePoint(first + uint(i), scramble));
        const vec3 lookup = lw_warpDirection(s, smp.direction, jacobian);
        const vec3 weight = lw_reflectance(s, m, smp.direction) * lw_forwardWeight(s, smp.direction, lookup, jacobian) / smp.pdf;
        const float lod = lw_environmentLod(lodBase, smp.pdf, jacobian, levels);
        sum += weight * lw_environment(environment, viewToWorld, lookup, lod);
    }
    return sum / float(count);
}

#endif  // LW_LIGHTING_GLSL
