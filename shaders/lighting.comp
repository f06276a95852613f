#version 450
#extension GL_EXT_control_flow_attributes : require
// Shade and WarpedLighting (docs/lighting.md): reflected radiance of delta lights ((J) form,
// exact per light) and of the environment (form = mis: BRDF and environment samples combined
// by multiple importance sampling, Lambert's and toon's default; form = forward: the (F) form,
// filtered importance sampling, glossy's default; form = jacobian: the (J) form, environment
// importance sampling) at every G-buffer pixel,
// warped by the curvature when warping is on. Background pixels show the environment seen
// through the pixel (alpha 0); surfaces have alpha 1.
#include "include/lighting.glsl"

// Compiled once per material, form and node (LightingPass::setup): LW_MATERIAL is an
// LW_MATERIAL_*, LW_FORM an LW_FORM_* (lw::EnvironmentForm), LW_WARP 1 for WarpedLighting and 0
// for Shade, LW_ENVIRONMENT 1 when env_samples > 0, LW_SCALING 1 when `scaling` > 0 (radiance
// scaling per light, lighting.glsl's lw_scaled), LW_LIT_SPHERE_PAIR 1 for the lit_sphere material's
// convex/concave pair, so that each variant carries only its own
// code (lavapipe runs both sides of every branch, taken or not: Shade with the warp's code cost
// twice as much, delta lights with the environment's code 1.7 times).
#if !defined(LW_MATERIAL) || !defined(LW_FORM) || !defined(LW_WARP) || !defined(LW_ENVIRONMENT) || !defined(LW_SCALING) || \
    !defined(LW_LIT_SPHERE_PAIR)
#error "lighting.comp needs LW_MATERIAL, LW_FORM, LW_WARP, LW_ENVIRONMENT, LW_SCALING and LW_LIT_SPHERE_PAIR"
#endif
// The curvature is read by the warp, the radiance scaling and the lit-sphere pair's mix.
#define LW_READS_CURVATURE (LW_SCALING != 0 || LW_LIT_SPHERE_PAIR != 0)

layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0) uniform sampler2D normals;     // xyz view-space normal, w coverage
layout(set = 0, binding = 1) uniform sampler2D depths;      // linear view depth, 0 = background
layout(set = 0, binding = 2) uniform sampler2D albedos;     // rgb linear base color
layout(set = 0, binding = 3) uniform sampler2D curvature;   // kappa_u, kappa_v, u.x, u.y; read when LW_WARP or LW_READS_CURVATURE
layout(set = 0, binding = 4) uniform sampler2D environment; // lat-long, full mip chain
// The result, which while accumulating is also the running mean of the frames since the last
// reset (lw::ProgressiveAccumulation): the graph keeps it from frame to frame, and it is read
// back only while accumulationIndex > 0.
layout(set = 0, binding = 5, rgba32f) uniform image2D color;

// Host-written each frame (one buffer per frame in flight): lw::LightingFrameHeader, then
// the lights (lw::GpuLight).
layout(set = 0, binding = 6, std430) readonly buffer FrameData {
    mat4 viewToWorld;       // rotation part used
    float controlExponent;  // lw::controlExponent of the material (0: no control variate): `filtered` is its map
    int warpWeight;         // LW_WARP_WEIGHT_*
    int accumulationIndex;  // frames accumulated in `color` before this one; -1: accumulation off
    int environmentLightBegin;  // lights[begin .. lightCount - 1] are the environment's, their children after them
    ivec2 pixelOrigin;      // the output's first pixel in the image (a tile of a still; else 0)
    float scalingEnhancement;  // `scaling`: e of the radiance scaling per light (LW_SCALING)
    int scalingInvert;         // `scaling_invert`: 1 flips its curvature and the lit-sphere pair's
    float litSphereTransition; // `transition`: the lit-sphere pair's mixing strength (LW_LIT_SPHERE_PAIR)
    float padding0, padding1, padding2;
    LwLight lights[];       // at byte 112
} frameData;

// The importance-sampling tables of the environment's level 0 (lw::EnvironmentDistribution,
// as floats), built once per EnvironmentMap: the marginal CDF over rows (height + 1 entries),
// then one conditional CDF per row (width + 1 entries each); read for the density of a
// BRDF sample (lw_environmentPdf).
layout(set = 0, binding = 7, std430) readonly buffer EnvironmentTables {
    uint width;
    uint height;
    float cdf[];
} environmentTables;

// std430 twin of lw::GpuEnvironmentSample: a direction l' drawn from the tables (view space),
// its density per sr (0: none, a pole) and L_i(l') at lod 0.
struct LwEnvironmentSample {
    vec3 direction;
    float pdf;
    vec3 radiance;
    float padding;
};

// The frame's environment sample pool (lw::environmentPoolSample, written by the host each
// frame): kPoolGroups x kPoolFrames blocks of the per-pixel count; a pixel reads the block
// lw_poolBlock gives it.
layout(set = 0, binding = 11, std430) readonly buffer EnvironmentSamples {
    LwEnvironmentSample samples[];
} environmentSamples;

// What the sampled forms integrate: the residual min(L, T) of the environment while its excess
// is carried by lights (env_lights > 0, appended to `lights`), else the environment itself.
// The background and the mirror always see `environment`.
layout(set = 0, binding = 9) uniform sampler2D residual;

// The cosine-power-filtered radiance of `residual` (lw::environmentCosinePower: (m + 1) / (2 pi)
// Integral max(d.l, 0)^m L_i(l) dl per direction d, lat-long, m = controlExponent): the integral
// of the MIS form's control variate.
layout(set = 0, binding = 10) uniform sampler2D filtered;
#if LW_MATERIAL == LW_MATERIAL_LIT_SPHERE
// The lit_sphere material's picture (lw::uploadLitSphere): row 0 at the top, clamped at the edges.
layout(set = 0, binding = 12) uniform sampler2D litSphere;
#if LW_LIT_SPHERE_PAIR
layout(set = 0, binding = 13) uniform sampler2D litSphereConcave;  // the pair's, read where the surface is concave
#endif
#endif

// lw::LightingConstants (passes/lighting_blocks.hpp), 128 bytes.
layout(push_constant) uniform Params {
    LwView view;
    int lightCount;
    int environmentSamples;
    uint seed;
    float exponent;
    int bands;
    float environmentIntensity;
    float alpha;
    float c0;
    float sigma;
    int profile;
    int warp;  // 0: curvature never read, lambda = (1, 1)
} params;

// lw::reference::environmentPoolBlock: the block of the pool a pixel of `scramble` reads in frame `index`;
// the salt keeps it independent of the BRDF points.
uint lw_poolBlock(uvec2 scramble, uint index) {
    const uvec2 hash = uvec2(lw_pcgHash(scramble.x ^ LW_POOL_BLOCK_SALT), lw_pcgHash(scramble.y));
    return (hash.x % LW_POOL_GROUPS) * LW_POOL_FRAMES + (hash.y + index) % LW_POOL_FRAMES;
}

// lw::EnvironmentDistribution::pdf: the density the pool's entries are drawn with (EnvironmentDistribution::sample), O(1).
float lw_environmentPdf(vec2 uv) {
    const uint width = environmentTables.width;
    const uint height = environmentTables.height;
    const uint row = min(uint(clamp(uv.y, 0.0, 1.0) * float(height)), height - 1u);
    const uint column = min(uint(fract(uv.x) * float(width)), width - 1u);
    const uint rowStart = height + 1u + row * (width + 1u);
    const float rowDensity = (environmentTables.cdf[row + 1u] - environmentTables.cdf[row]) * float(height);
    const float columnDensity =
        (environmentTables.cdf[rowStart + column + 1u] - environmentTables.cdf[rowStart + column]) * float(width);
    return rowDensity * columnDensity / lw_latLongJacobian(uv.y);
}

// The (J) form, L' = Integral rho(e, W^-1(l')) <n . W^-1(l')> L_i(l') J(l') dl', with the `count`
// directions l' of the pool's entries first .. first + count - 1: lw::reference::jacobianEnvironment.
vec3 lw_jacobianEnvironment(LwSurface s, LwMaterial m, int count, uint first) {
    vec3 sum = vec3(0.0);
    [[dont_unroll]] for (int i = 0; i < count; ++i) {
        const LwEnvironmentSample entry = environmentSamples.samples[first + uint(i)];
        if (!(entry.pdf > 0.0)) continue;
        sum += lw_warpedReflectance(s, m, entry.direction, 0.0) * entry.radiance / entry.pdf;
    }
    return sum / float(count);
}

// lw::reference::controlVariate: h(l') = weight (m + 1) / (2 pi) sum_j w_j max(a_j . l', 0)^m L_i(l'), its
// integral weight sum_j w_j P_m(a_j) from `filtered`. Lambert and toon: the unwarped cosine lobe
// (one tap, a = n, m = 1); glossy: the image of the Phong lobe under the warp, five taps along
// its major axis about W(r), with the integrand's integral. beta (lw::reference::controlVariateWeight)
// shrinks with the warp.
const float LW_CONTROL_TAP_WEIGHTS[LW_CONTROL_TAPS] = float[](LW_CONTROL_TAP_WEIGHT_LIST);
struct LwControlVariate {
    vec3 weight;
    vec3 taps[LW_CONTROL_TAPS];  // unit axes; taps[0] alone for Lambert and toon (lw::reference::ControlVariate::tapCount 1)
};
LwControlVariate lw_controlVariate(LwSurface s, LwMaterial m) {
    LwControlVariate control;
    control.weight = vec3(0.0);
    const float m_h = frameData.controlExponent;
    const float warp = abs(log(s.lambda.x)) + abs(log(s.lambda.y));
    if (m.kind != LW_MATERIAL_GLOSSY) {
        control.taps[0] = s.n;
        if (m_h > 0.0) control.weight = exp(-LW_COSINE_CONTROL_FALLOFF * warp) * s.albedo;
        return control;
    }
    float jacobian;
    const vec3 axis = lw_warpDirection(s, s.r, jacobian);
    // The lobe's image: the warp's secants one standard deviation (per axis 1 / sqrt(n + 3))
    // either side of r. Their Gram matrix's eigenvalues are the squared stretches of its axes; the
    // taps' spread along the major one supplies its variance beyond the minor one's,
    // (major - minor) / (n + 3): continuous, 0 where the image is round and its axes are arbitrary.
    vec3 offset = vec3(0.0);
    if (s.warped) {
        const float delta = inversesqrt(m.exponent + 3.0);
        const vec3 t1 = normalize(cross(s.r, abs(s.r.z) < 0.9 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0)));
        const vec3 t2 = cross(s.r, t1);
        float unused;
        const vec3 d1 = (lw_warpDirection(s, normalize(s.r + delta * t1), unused) -
                         lw_warpDirection(s, normalize(s.r - delta * t1), unused)) / (2.0 * delta);
        const vec3 d2 = (lw_warpDirection(s, normalize(s.r + delta * t2), unused) -
                         lw_warpDirection(s, normalize(s.r - delta * t2), unused)) / (2.0 * delta);
        const float g11 = dot(d1, d1), g22 = dot(d2, d2), g12 = dot(d1, d2);
        const float angle = 0.5 * atan(2.0 * g12, g11 - g22);  // of the major eigenvector, free of cancellation
        const float difference = sqrt((g11 - g22) * (g11 - g22) + 4.0 * g12 * g12);  // major - minor
        vec3 majorAxis = cos(angle) * d1 + sin(angle) * d2;
        majorAxis -= dot(majorAxis, axis) * axis;  // tangent at W(r): the taps lie symmetric about it
        // Five taps (1, 4, 6, 4, 1) / 16 at -2t .. 2t have variance t^2.
        if (dot(majorAxis, majorAxis) > 0.0) offset = sqrt(difference / (m.exponent + 3.0)) * normalize(majorAxis);
    }
    for (int j = 0; j < LW_CONTROL_TAPS; ++j) control.taps[j] = normalize(axis + float(j - 2) * offset);
    // The integral of rho <n.l> N(l) over the lobe: albedo <n.r>+ N(r).
    if (m_h > 0.0)
        control.weight = exp(-LW_GLOSSY_CONTROL_FALLOFF * warp) * max(dot(s.n, s.r), 0.0) *
                         lw_forwardWeight(s, s.r, axis, jacobian) * s.albedo;
    return control;
}
// Integral h = weight sum_j w_j P_m(a_j).
vec3 lw_controlIntegral(LwControlVariate control, LwMaterial m, mat3 viewToWorld) {
    if (m.kind != LW_MATERIAL_GLOSSY)
        return control.weight * textureLod(filtered, lw_latLongUv(viewToWorld * control.taps[0]), 0.0).rgb;
    vec3 sum = vec3(0.0);
    for (int j = 0; j < LW_CONTROL_TAPS; ++j)
        sum += LW_CONTROL_TAP_WEIGHTS[j] * textureLod(filtered, lw_latLongUv(viewToWorld * control.taps[j]), 0.0).rgb;
    return control.weight * sum;
}
// h(lookup) / J: a sample's share of the control variate (m at least 1: pow(0, 0) is undefined,
// and without a control variate the weight is 0 anyway).
vec3 lw_controlLobe(LwControlVariate control, LwMaterial m, vec3 lookup, float jacobian) {
    if (m.kind != LW_MATERIAL_GLOSSY) return control.weight * (max(dot(control.taps[0], lookup), 0.0) / (LW_PI * jacobian));
    const float m_h = max(frameData.controlExponent, 1.0);
    float lobe = 0.0;
    for (int j = 0; j < LW_CONTROL_TAPS; ++j) lobe += LW_CONTROL_TAP_WEIGHTS[j] * pow(max(dot(control.taps[j], lookup), 0.0), m_h);
    return control.weight * ((m_h + 1.0) / (2.0 * LW_PI) * lobe / jacobian);
}

// The MIS form (lw::reference::misEnvironment): floor(count / 2) BRDF samples (none
// for Lambert and toon, lw::misSampleCounts) and the rest from the pool (the environment tables),
// combined by the balance heuristic in the lookup space l' = W(l); every sample adds
// (rho <n.l> N(l) L_i(l') - h(l') / J(l')) / (n_b p_brdf(l) + n_e p_env(l') / J(l')), with the
// control variate h (lw_controlVariate), whose integral comes from `filtered`.
vec3 lw_misEnvironment(LwSurface s, LwMaterial m, sampler2D environment, mat3 viewToWorld, int count, uvec2 scramble,
                       uint block) {
    const int brdfCount = m.kind == LW_MATERIAL_GLOSSY ? count / 2 : 0;
    const int environmentCount = count - brdfCount;
    const LwControlVariate control = lw_controlVariate(s, m);
    vec3 sum = lw_controlIntegral(control, m, viewToWorld);
    const uint firstBrdf = block * uint(brdfCount);
    [[dont_unroll]] for (int i = 0; i < brdfCount; ++i) {
        const lw_DirectionSample smp = lw_sampleBrdf(s, m, lw_samplePoint(firstBrdf + uint(i), scramble));
        float jacobian;
        const vec3 lookup = lw_warpDirection(s, smp.direction, jacobian);
        const vec2 uv = lw_latLongUv(viewToWorld * lookup);
        const float density = float(brdfCount) * smp.pdf + float(environmentCount) * lw_environmentPdf(uv) / jacobian;
        sum += (lw_reflectance(s, m, smp.direction) * lw_forwardWeight(s, smp.direction, lookup, jacobian) -
                lw_controlLobe(control, m, lookup, jacobian)) *
               textureLod(environment, uv, 0.0).rgb / density;
    }
    const uint firstEnvironment = lw_poolBlock(scramble, block) * uint(environmentCount);
    [[dont_unroll]] for (int i = 0; i < environmentCount; ++i) {
        const LwEnvironmentSample entry = environmentSamples.samples[firstEnvironment + uint(i)];
        if (!(entry.pdf > 0.0)) continue;
        float jacobian;
        const vec3 lookup = entry.direction;
        const vec3 l = lw_unwarpDirection(s, lookup, jacobian);
        const float density = float(brdfCount) * lw_brdfPdf(s, m, l) + float(environmentCount) * entry.pdf / jacobian;
        sum += (lw_reflectance(s, m, l) * lw_forwardWeight(s, l, lookup, jacobian) - lw_controlLobe(control, m, lookup, jacobian)) *
               entry.radiance / density;
    }
    return sum;
}

// The lights' reflected radiance. An environment light whose widened glossy lobe reaches it with a
// share above LW_REFINE_SHARE of its peak is weighed as its children instead
// (lw::kEnvironmentLightChildren, docs/lighting.md "Refined lights"), fully from twice that share
// on and blended below, so that the image stays continuous where the refinement starts. The
// lights to refine are noted, LW_REFINE_BATCH at a time, and refined after the loop over the
// lights: lavapipe runs both sides of a branch, so refining inside that loop cost every light's
// children, while a loop runs only as long as its longest lane. Only glossy refines (the share is
// 0 otherwise, and the compiler drops the rest).
const int LW_REFINE_BATCH = 16;
vec3 lw_lights(LwSurface s, LwMaterial m) {
    vec3 radiance = vec3(0.0);
    int refine[LW_REFINE_BATCH];
    float refinedWeight[LW_REFINE_BATCH];  // how much of the light the children replace
    vec3 alone[LW_REFINE_BATCH];           // the light's own reflected radiance
    int i = 0;
    [[dont_unroll]] while (i < params.lightCount) {
        int count = 0;
        [[dont_unroll]] for (; i < params.lightCount && count < LW_REFINE_BATCH; ++i) {
            const LwLight light = frameData.lights[i];
            vec3 l;
            const vec3 incident = lw_lightIrradiance(light, s.p, l);
            float share;
            const vec3 reflected = lw_warpedReflectance(s, m, l, light.spread, share) * incident;
            if (share > LW_REFINE_SHARE) {
                refine[count] = i;
                refinedWeight[count] = min(share / LW_REFINE_SHARE - 1.0, 1.0);
                alone[count] = reflected;
                ++count;
            } else {
                radiance += reflected;
            }
        }
        [[dont_unroll]] for (int k = 0; k < count; ++k) {
            const int first = params.lightCount + LW_LIGHT_CHILDREN * (refine[k] - frameData.environmentLightBegin);
            vec3 refined = vec3(0.0);
            [[dont_unroll]] for (int j = first; j < first + LW_LIGHT_CHILDREN; ++j) {
                const LwLight child = frameData.lights[j];  // directional, as the environment's lights
                refined += lw_warpedReflectance(s, m, child.vector, child.spread) * child.radiance;
            }
            radiance += mix(alone[k], refined, refinedWeight[k]);
        }
    }
    return radiance;
}

// The RadianceScaling node's `analysis` curvature (docs/techniques.md) at strength e: the tanh
// of the mean curvature times max(sigma, 1), times the interior weight 1/2 (the analysis is
// renormalized at contours), negated by `scaling_invert`. At the enhancement `scaling` it is the
// radiance scaling's beta, at `transition` the lit-sphere pair's c_t.
float lw_scalingCurvature(vec4 tensor, float strength) {
    const float c0 = lw_radianceCurvatureFromAnalysis(tensor.x, tensor.y, params.sigma);
    const float c = lw_radianceWeightedCurvature(lw_radianceCurvature(c0, strength), 1.0);
    return frameData.scalingInvert != 0 ? -c : c;
}

// Writes `value` (this frame's estimate) to `color`, or, while accumulating, the running mean
// of the frames since the reset: mean_k = mean_(k-1) + (value - mean_(k-1)) / (k + 1).
void lw_store(ivec2 pixel, vec4 value) {
    const int index = frameData.accumulationIndex;
    if (index > 0) {
        const vec4 previous = imageLoad(color, pixel);
        value = previous + (value - previous) / float(index + 1);
    }
    imageStore(color, pixel, value);
}

void main() {
    const ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, imageSize(color)))) return;
    // params.view is the whole image's: a tile of it sees and samples as the image does.
    const ivec2 imagePixel = pixel + frameData.pixelOrigin;
    const mat3 viewToWorld = mat3(frameData.viewToWorld);
    const float depth = texelFetch(depths, pixel, 0).r;
    if (!(depth > 0.0)) {
        const vec3 ray = -lw_toEye(params.view, imagePixel, 1.0);
        lw_store(pixel, vec4(params.environmentIntensity * lw_environment(environment, viewToWorld, ray, 0.0), 0.0));
        return;
    }
    const bool warpOn = LW_WARP != 0 && params.warp != 0;
    const vec4 curvatureTexel = warpOn || LW_READS_CURVATURE ? texelFetch(curvature, pixel, 0) : vec4(0.0);
    LwSurface s = lw_makeSurface(params.view, imagePixel, depth, texelFetch(normals, pixel, 0).xyz,
                                 texelFetch(albedos, pixel, 0).rgb, warpOn, curvatureTexel, params.sigma, params.alpha,
                                 params.c0, params.profile, frameData.warpWeight);
#if LW_SCALING
    s.scalingDecay = exp(-lw_scalingCurvature(curvatureTexel, frameData.scalingEnhancement));
#endif
    const LwMaterial m = LwMaterial(LW_MATERIAL, params.exponent, params.bands);
#if LW_MATERIAL == LW_MATERIAL_LIT_SPHERE
    // A lit sphere is a view-space environment seen in a mirror sphere: the picture at m, the
    // normal that reflects the eye to the (warped) mirror direction. Unwarped m is n.
    const vec2 uv = lw_litSphereUv(s);
    vec3 picture = textureLod(litSphere, uv, 0.0).rgb;
#if LW_LIT_SPHERE_PAIR
    // MeshLab's pair: the concave picture mixed towards the convex one by the curvature.
    const float convexShare = lw_radianceSphereTransition(lw_scalingCurvature(curvatureTexel, frameData.litSphereTransition));
    picture = mix(textureLod(litSphereConcave, uv, 0.0).rgb, picture, convexShare);
#endif
    lw_store(pixel, vec4(lw_litSphereRadiance(picture, s), 1.0));
    return;
#endif

    vec3 radiance = lw_lights(s, m);
    if (LW_ENVIRONMENT != 0 && params.environmentSamples > 0) {
        const uvec2 scramble = lw_pixelScramble(uvec2(imagePixel), params.seed);
        const uint block = uint(max(frameData.accumulationIndex, 0));
        const int count = params.environmentSamples;
        vec3 environmentTerm;
        if (m.kind == LW_MATERIAL_MIRROR) {
            environmentTerm = lw_forwardEnvironment(s, m, environment, viewToWorld, count, scramble, 0u);
        } else if (LW_FORM == LW_FORM_JACOBIAN) {
            environmentTerm = lw_jacobianEnvironment(s, m, count, lw_poolBlock(scramble, block) * uint(count));
        } else if (LW_FORM == LW_FORM_MIS) {
            environmentTerm = lw_misEnvironment(s, m, residual, viewToWorld, count, scramble, block);
        } else {
            environmentTerm = lw_forwardEnvironment(s, m, residual, viewToWorld, count, scramble, block);
        }
        radiance += params.environmentIntensity * environmentTerm;
    }
    lw_store(pixel, vec4(radiance, 1.0));
}
