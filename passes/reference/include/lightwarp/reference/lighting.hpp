#pragma once
// CPU twin of the per-pixel lighting estimator of shaders/include/lighting.glsl and
// shaders/lighting.comp (docs/lighting.md), in double precision, same formulas, same
// branches, same sample sequence. It is the reference the GPU nodes (Shade,
// WarpedLighting) are tested against, for both environment forms: (F) (BRDF-lobe sampling,
// filtered lookups) and (J) (environment importance sampling, lod-0 lookups, `form = jacobian`),
// the cross-check of the (F) form. Tests only: the runtime's share of this work (the sampling
// distribution, the pool, the GPU structs) is in environment_sampling.hpp and lighting_types.hpp.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "lightwarp/environment_lights.hpp"
#include "lightwarp/environment_sampling.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/lighting_types.hpp"
#include "lightwarp/shading.hpp"
#include "lightwarp/warp.hpp"

namespace lw {

class Context;
class Image;

namespace reference {

struct WarpParams {
    bool enabled = false;  // false: the curvature is not read, lambda = (1, 1)
    double sigma = 2.0;    // the curvature's scale (`scale`), also the radiance scaling's
    double alpha = 1.0;
    double c0 = 0.25;
    WarpProfile profile = WarpProfile::Signed;
    WarpWeight weight = WarpWeight::Brightness;
};

// Every level of an RGBA16F image in SHADER_READ_ONLY_OPTIMAL (an EnvironmentMap's image), as
// the GPU samples it.
MipChain readBackMipChain(const Context& context, const Image& image);

struct Surface {
    glm::dvec3 p, n, e, r, albedo;
    LocalFrameD frame{};
    glm::dvec2 lambda{1.0};
    bool warped = false;
    WarpWeight weight = WarpWeight::Brightness;
    // The radiance scaling per light (`scaling`, reference::scaled): sigma(shading, beta) on every
    // direction's reflected light, e^-beta here.
    bool scaled = false;
    double scalingDecay = 1.0;
};

// The radiance scaling per light (`scaling`, `scaling_invert`): enhancement 0 is off.
struct ScalingParams {
    double enhancement = 0.0;
    bool invert = false;
};
// beta of the radiance scaling per light at a curvature texel: the RadianceScaling node's
// `analysis` source, radianceWeightedCurvature(radianceCurvature((kappa_u + kappa_v) max(sigma,
// 1), e), 1), negated by `invert`.
double scalingCurvature(const ScalingParams& scaling, glm::vec4 curvature, double sigma);
// `value`, light reflected from one direction whose shading value is `shading`, times
// sigma(shading, beta) when s is scaled.
glm::dvec3 scaled(const Surface& s, const glm::dvec3& value, double shading);

// lw_makeSurface: position, eye vector, normal (e when the normal is zero), mirror direction
// and the warp: lambda from the curvature, skipped unless some lambda differs from 1.
Surface makeSurface(const ViewUniforms& view, glm::ivec2 pixel, float depth, glm::vec3 normal, glm::vec3 albedo,
                    const WarpParams& warp, glm::vec4 curvature);

// rho(e, l) times the cosine response (toon: the quantized response; mirror: 0), scaled with
// the shading value max(n.l, 0) (Lambert), the toon response or the Phong lobe (r.l)^n.
glm::dvec3 reflectance(const Surface& s, const MaterialParams& m, const glm::dvec3& l);
// The Phong exponent that weighs a source of directions spread around l (mean squared angular
// distance `spread`) as the exponent-n lobe weighs the whole source, to second order: the lobe
// ~ exp(-n theta^2 / 2) convolved with the source's per-axis variance spread / 2,
// n' = n / (1 + n spread / 2) (docs/lighting.md, "Environment lights").
double widenedExponent(double exponent, double spread);
// (J) form for light from l: rho(e, W^-1(l)) <n . W^-1(l)> times the warp's weight, J(l) or
// brightnessWeight(l, W^-1(l)); a glossy lobe weighs a source of `spread` around l with
// widenedExponent(n, spread J(l)) (the unwarp scales squared distances by J), and `share` is then
// that lobe's value at W^-1(l) over its peak (else 0).
glm::dvec3 warpedReflectance(const Surface& s, const MaterialParams& m, const glm::dvec3& l, double spread, double& share);
glm::dvec3 warpedReflectance(const Surface& s, const MaterialParams& m, const glm::dvec3& l, double spread = 0.0);
// The factor the warp's weight puts on the (F) integrand at l with lookup W(l), J = dl/dl' there:
// 1 for WarpWeight::Jacobian, brightnessWeight(W(l), l) / J for WarpWeight::Brightness.
double forwardWeight(const Surface& s, const glm::dvec3& l, const glm::dvec3& lookup, double jacobian);
// Radiance scale of a delta light at p and the unit direction `l` toward it.
glm::dvec3 lightIrradiance(const GpuLight& light, const glm::dvec3& p, glm::dvec3& l);
// W(d) in view space and J = dl/dl' at the warped direction (1 when not warped).
glm::dvec3 warpDirection(const Surface& s, const glm::dvec3& d, double& jacobian);
// W^-1(d) in view space and J = dl/dl' at d (1 when not warped).
glm::dvec3 unwarpDirection(const Surface& s, const glm::dvec3& d, double& jacobian);
// A direction from the BRDF lobe (cosine around n for Lambert, the Phong lobe around r for
// glossy, uniform over the hemisphere around n for toon, whose response over the cosine density
// is unbounded at grazing angles) and its density.
DirectionSample<double> sampleBrdf(const Surface& s, const MaterialParams& m, glm::dvec2 xi);
// The density sampleBrdf draws l with.
double brdfPdf(const Surface& s, const MaterialParams& m, const glm::dvec3& l);
// lod = clamp(0.5 (log2(w h / (4 pi N)) - log2(pdf J)), 0, levels - 1).
double environmentLod(uint32_t width, uint32_t height, int count, double pdf, double jacobian, uint32_t levels);

// Sum over the lights of warpedReflectance * irradiance. lights[environmentLightBegin ..] are
// environment lights with kEnvironmentLightChildren children each, lights[begin + i]'s at
// children[k i .. k i + k - 1] (EnvironmentLights::children); one with a share
// (warpedReflectance) above kLightRefineShare is weighed as its children, fully from twice that
// share on and blended linearly below (a continuous image). No children: no refinement.
glm::dvec3 deltaLighting(const Surface& s, const MaterialParams& m, const std::vector<GpuLight>& lights,
                         size_t environmentLightBegin = 0, const std::vector<GpuLight>& children = {});

// Every BRDF-lobe estimate takes `count` points of the scrambled sequence starting at point
// `accumulationIndex * count`: frame k of a progressive accumulation continues the sequence of
// frames 0 .. k-1 (docs/lighting.md, "Progressive accumulation"); the environment-table samples
// come from the frame's pool (below), whose blocks a pixel steps through likewise.

// How far the GPU may move an estimate where its sampler or float arithmetic rounds what the
// reference computes exactly (the GPU tests add it to their tolerances):
// - perLod: sum_i |weight_i dL/dlod| over the filtered lookups whose lod is not clamped, how far
//   the estimate moves per unit of every lod; a sampler snaps the lod to mipmapPrecisionBits
//   (lavapipe advertises 4 bits);
// - perSubTexel: sum_i |weight_i| times the most lookup i moves per unit of movement of each of
//   its texel-grid fractions (|dL/dfx| + |dL/dfy| + |d2L/dfx dfy|, a bound for moves up to 1); a
//   sampler rounds the fractions to subTexelPrecisionBits (lavapipe 8), so a lookup across a
//   steep step between texels errs by up to 1/256 of the step (seed 2041331147: a sharp glossy
//   lobe's MIS samples at a dark pixel, 0.8 % off);
// - toonEdge: sum_i |weight_i L_i| / bands over the toon samples whose response lies within
//   kToonEdgeWidth of a band edge: what float arithmetic may move the estimate by where a
//   sample's n.l falls on the other side of the edge (ceil is discontinuous there, and the
//   samples turn with n, so no nudge of the normal moves them across it).
struct SamplingSensitivity {
    glm::dvec3 perLod{0.0};
    glm::dvec3 perSubTexel{0.0};
    glm::dvec3 toonEdge{0.0};
};

// (F) form with `count` BRDF-lobe samples, point i = samplePoint(first + i, scramble). `filtered`
// uses the GPU's explicit lod for the (accumulationIndex + 1) count samples the accumulated mean
// holds after this frame (the filter narrows as frames accumulate); false looks every sample up
// at lod 0 (the unfiltered map, the function the (J) cross-check integrates). `sensitivity`, when
// given, receives the estimate's (per sample, divided by count like the estimate).
glm::dvec3 forwardEnvironment(const Surface& s, const MaterialParams& m, const MipChain& environment,
                              const glm::dmat3& viewToWorld, int count, glm::uvec2 scramble, bool filtered = true,
                              uint32_t accumulationIndex = 0, SamplingSensitivity* sensitivity = nullptr);
// How close to a band edge (in n.l) a float n.l may land on its other side: 100x the float
// error of a unit direction's dot product.
inline constexpr double kToonEdgeWidth = 1e-5;

// The block (entries block n .. block n + n - 1) a pixel of scramble `scramble` (pixelScramble)
// reads in frame `accumulationIndex`: with h a hash of the scramble (independent of the BRDF
// points), group h.x mod kPoolGroups, its block (h.y + accumulationIndex) mod kPoolFrames.
uint32_t environmentPoolBlock(glm::uvec2 scramble, uint32_t accumulationIndex);

// (J) form: L' = Integral rho(e, W^-1(l')) <n . W^-1(l')> L_i(l') J dl' with the `count` l' of
// the pixel's pool block (environmentPoolBlock), L_i the map's level 0 at lod 0.
glm::dvec3 jacobianEnvironment(const Surface& s, const MaterialParams& m, const MipChain& environment,
                               const EnvironmentDistribution& distribution, const glm::dmat3& viewToWorld, int count,
                               glm::uvec2 scramble, glm::uvec2 poolScramble, uint32_t accumulationIndex = 0);

// The MIS form's control variate (docs/lighting.md, "The filtered map as a control variate"):
// h(l') = weight (m + 1) / (2 pi) sum_j w_j max(a_j . l', 0)^m L_i(l'), whose integral
// weight sum_j w_j P_m(a_j) is read from the cosine-power map (environmentCosinePower) of what is
// integrated, so the samples estimate only g - h: unbiased for any h. Lambert and toon: the
// unwarped cosine lobe (one tap a = n, m = 1, weight beta albedo), Lambert's integrand exactly
// when unwarped. Glossy: the image under the warp of the Phong lobe about r, where the warped
// integrand g(l') = rho <n.l> N(l) J(l') L_i(l') lies, as kControlTaps round lobes of exponent
// m = controlExponent along its major axis about W(r) (the secants of the warp either side of r
// give the axis and its stretch; the taps' spread supplies the major axis's variance beyond
// their own), weighted kControlTapWeights, (1, 4, 6, 4, 1) / 16, with g's integral over the lobe, weight =
// beta albedo <n.r>+ N(r): unwarped, one Phong lobe about r, the integrand itself seen head-on
// (r = n) for exponent m - 1. beta = controlVariateWeight.
struct ControlVariate {
    glm::dvec3 weight{0.0};
    int tapCount = 1;                             // 1 (Lambert, toon): taps[0] alone, weight 1
    std::array<glm::dvec3, kControlTaps> taps{};  // unit axes
    double exponent = 1.0;
};
// beta: 1 unwarped; shrinking with the warp that moves the integrand away from the unwarped lobe,
// exp(-k (|ln lu| + |ln lv|)) with k = kCosineControlFalloff for the cosine lobe and the steeper
// kGlossyControlFalloff for the narrower Phong lobe; 0 without a control variate.
double controlVariateWeight(const Surface& s, const MaterialParams& m);
ControlVariate controlVariate(const Surface& s, const MaterialParams& m);
// The integral of h: weight sum_j w_j P_m(a_j), P_m read (bilinear) from `filtered`.
glm::dvec3 controlIntegral(const ControlVariate& control, const MipChain& filtered, const glm::dmat3& viewToWorld);

// The MIS form (Lambert's and toon's default): the (F) and (J) estimators combined by the balance heuristic
// in the lookup space l' = W(l), where a BRDF sample l has density p_brdf(l) J(W(l)) and an
// environment sample l' has p_env(l') (docs/lighting.md). Each sample contributes
// (rho <n.l> N(l) L_i(l') - h(l') / J(l')) / (n_brdf p_brdf(l) + n_env p_env(l') / J(l')),
// l = W^-1(l'), L_i the level 0 at lod 0, with the control variate h (controlVariate), whose
// integral is read from `filtered` (environmentCosinePower(controlExponent(m)) of what is
// integrated; may be null only when controlExponent(m) is 0) and added: unbiased. BRDF point i =
// samplePoint(accumulationIndex n_brdf + i, scramble), environment sample i = entry i of the
// pixel's pool block (environmentPoolBlock). `magnitude`, when given, receives the sum of the
// magnitudes of the terms before they cancel (the control variate's integral, and each sample's
// two products): float rounding on the GPU is relative to them, not to their sum; `sensitivity`
// the sampled lookups' (the BRDF samples' and the control integral's; the pool's radiance comes
// from a buffer).
glm::dvec3 misEnvironment(const Surface& s, const MaterialParams& m, const MipChain& environment,
                          const EnvironmentDistribution& distribution, const MipChain* filtered, const glm::dmat3& viewToWorld,
                          int count, glm::uvec2 scramble, glm::uvec2 poolScramble, uint32_t accumulationIndex = 0,
                          glm::dvec3* magnitude = nullptr, SamplingSensitivity* sensitivity = nullptr);

// Everything lighting.comp reads besides the images: its push constants and frame buffer.
struct LightingSettings {
    ViewUniforms view;
    glm::dmat3 viewToWorld{1.0};
    std::vector<GpuLight> lights;
    // lights[environmentLightBegin ..] are the environment's, refined into `lightChildren`
    // (deltaLighting); the GPU reads the children after the lights.
    size_t environmentLightBegin = 0;
    std::vector<GpuLight> lightChildren;
    int environmentSamples = 0;
    // The frame's scramble seed: the node's `seed` offset plus the number of the accumulation's
    // first frame (of the frame itself when not accumulating); the pool's scramble takes both.
    uint32_t seed = 0;
    uint32_t seedOffset = 0;
    MaterialParams material;
    double environmentIntensity = 1.0;
    WarpParams warp;
    EnvironmentForm form = EnvironmentForm::Mis;
    // The sampling tables of the environment's level 0 (EnvironmentMap::pixels()); required
    // by the Jacobian and MIS forms.
    const EnvironmentDistribution* distribution = nullptr;
    // What the sampled forms integrate when the environment is split (env_lights > 0: the
    // residual, with the split's lights in `lights`, its distribution in `distribution`); null:
    // the environment itself. The background and the mirror always see the environment.
    const MipChain* residual = nullptr;
    // environmentCosinePower(controlExponent(material)) of what the sampled forms integrate (the
    // residual when split), as the GPU reads it (half floats); required by the MIS form with a
    // control variate.
    const MipChain* filtered = nullptr;
    // Frames accumulated before this one (its sample block, above); the GPU's accumulated
    // image after K frames is the mean of the estimates for indices 0 .. K-1.
    uint32_t accumulationIndex = 0;
    // The lit_sphere material's picture as the GPU holds it (half floats); required by it.
    const ImageRGBA32F* litSphere = nullptr;
    // The radiance scaling per light, by the curvature texel at warp.sigma.
    ScalingParams scaling;
    // The lit_sphere material's pair (`lit_spheres` = pair): its concave picture, mixed in by
    // radianceSphereTransition of scalingCurvature at `transition` (with scaling.invert); null: the
    // convex picture alone.
    const ImageRGBA32F* litSphereConcave = nullptr;
    double transition = 0.5;
};

// What lighting.comp writes at one pixel: RGB radiance, alpha 1 for a surface, 0 for the
// background (the environment at lod 0 along the view ray). `magnitude`, when given, receives the
// sum of the magnitudes of its RGB's terms (misEnvironment's; the value itself for the other
// forms, whose terms are all non-negative); `sensitivity` its SamplingSensitivity (times the
// intensity, like the value).
glm::dvec4 shadePixel(const LightingSettings& settings, const MipChain& environment, glm::ivec2 pixel, float depth,
                      glm::vec3 normal, glm::vec3 albedo, glm::vec4 curvature, glm::dvec3* magnitude = nullptr,
                      SamplingSensitivity* sensitivity = nullptr);

}  // namespace reference
}  // namespace lw
