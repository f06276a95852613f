#pragma once
// CPU twin of the per-pixel lighting estimator of shaders/include/lighting.glsl and
// shaders/lighting.comp (docs/lighting.md), in double precision, same formulas, same
// branches, same sample sequence. It is the reference the GPU nodes (Shade,
// WarpedLighting) are tested against, for both environment forms: (F) (BRDF-lobe sampling,
// filtered lookups) and (J) (environment importance sampling, lod-0 lookups, `form = jacobian`),
// the cross-check of the (F) form.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/glm.hpp>

#include "lightwarp/environment_lights.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/host_layout.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/shading.hpp"
#include "lightwarp/warp.hpp"

namespace lw {

class Context;
class Image;

enum class ShadingModel : int32_t { Lambert = 0, Glossy = 1, Mirror = 2, Toon = 3 };
enum class LightType : int32_t { Directional = 0, Point = 1 };

// std430 twin of LwLight (lighting.glsl), view space: `vector` is the unit direction toward a
// directional light or a point light's position; `radiance` is the irradiance at normal
// incidence (directional) or the intensity, divided by the squared distance (point); `spread`
// the mean squared angular distance of the source's directions from `vector` (an environment
// light's cluster, EnvironmentLight::spread; 0 for a point or directional light), which widens
// the glossy lobe that weighs it (widenedExponent).
struct GpuLight {
    glm::vec3 vector{0.0f, 0.0f, 1.0f};
    LightType type = LightType::Directional;
    glm::vec3 radiance{0.0f};
    float spread = 0.0f;
};
inline const HostLayout& gpuLightLayout() {
    static const HostLayout layout = LW_HOST_LAYOUT(GpuLight, vector, type, radiance, spread);
    return layout;
}

// std430 twin of LwEnvironmentSample (lighting.comp): one entry of the frame's environment
// sample pool (EnvironmentPoolSample) in view space; pdf 0: no sample.
struct GpuEnvironmentSample {
    glm::vec3 direction{0.0f, 0.0f, 1.0f};
    float pdf = 0.0f;
    glm::vec3 radiance{0.0f};
    float padding = 0.0f;
};
inline const HostLayout& gpuEnvironmentSampleLayout() {
    static const HostLayout layout = LW_HOST_LAYOUT(GpuEnvironmentSample, direction, pdf, radiance, padding);
    return layout;
}

struct MaterialParams {
    ShadingModel kind = ShadingModel::Lambert;
    double exponent = 32.0;  // glossy
    int bands = 3;           // toon
};

struct WarpParams {
    bool enabled = false;  // false: the curvature is not read, lambda = (1, 1)
    double sigma = 2.0;
    double alpha = 1.0;
    double c0 = 0.25;
    WarpProfile profile = WarpProfile::Signed;
    WarpWeight weight = WarpWeight::Brightness;
};

// Bilinear filtering at uv of a width x height lat-long level as EnvironmentMap's sampler does
// within a level (u repeats, v clamps to the edge), texel(x, y) giving a texel's RGB.
template <class Texel>
glm::dvec3 latLongBilinear(uint32_t width, uint32_t height, glm::dvec2 uv, const Texel& texel) {
    const double x = uv.x * width - 0.5;
    const double y = uv.y * height - 0.5;
    const double x0 = std::floor(x);
    const double y0 = std::floor(y);
    const double fx = x - x0;
    const double fy = y - y0;
    const auto wrap = [&](double i) {
        const auto n = static_cast<int64_t>(width);
        return static_cast<uint32_t>(((static_cast<int64_t>(i) % n) + n) % n);
    };
    const auto clampRow = [&](double j) { return static_cast<uint32_t>(std::clamp(j, 0.0, double(height - 1))); };
    const uint32_t xa = wrap(x0), xb = wrap(x0 + 1.0), ya = clampRow(y0), yb = clampRow(y0 + 1.0);
    return (1.0 - fx) * (1.0 - fy) * texel(xa, ya) + fx * (1.0 - fy) * texel(xb, ya) + (1.0 - fx) * fy * texel(xa, yb) +
           fx * fy * texel(xb, yb);
}

// A mip chain as the GPU samples it, with EnvironmentMap's sampler emulated: textureLod with
// linear filtering inside a level (u repeats, v clamps to the edge) and linearly between
// floor(lod) and floor(lod) + 1, lod clamped to [0, levels - 1] (Vulkan 1.3, 16.6 and 16.8).
class MipChain {
public:
    explicit MipChain(std::vector<ImageRGBA32F> levels);
    // Every level of an RGBA16F image in SHADER_READ_ONLY_OPTIMAL (an EnvironmentMap's image).
    static MipChain readBack(const Context& context, const Image& image);

    glm::dvec3 sampleLod(glm::dvec2 uv, double lod) const;
    glm::dvec3 bilinear(uint32_t level, glm::dvec2 uv) const;
    uint32_t levels() const { return static_cast<uint32_t>(levels_.size()); }
    const ImageRGBA32F& level(uint32_t index) const { return levels_.at(index); }

private:
    std::vector<ImageRGBA32F> levels_;
};

struct Surface {
    glm::dvec3 p, n, e, r, albedo;
    LocalFrameD frame{};
    glm::dvec2 lambda{1.0};
    bool warped = false;
    WarpWeight weight = WarpWeight::Brightness;
};

// lw_makeSurface: position, eye vector, normal (e when the normal is zero), mirror direction
// and the warp: lambda from the curvature, skipped unless some lambda differs from 1.
Surface makeSurface(const ViewUniforms& view, glm::ivec2 pixel, float depth, glm::vec3 normal, glm::vec3 albedo,
                    const WarpParams& warp, glm::vec4 curvature);

// rho(e, l) times the cosine response (toon: the quantized response; mirror: 0).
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

// A light whose widened glossy lobe reaches it with a share above this of its peak is weighed
// as its children (docs/lighting.md, "Refined lights"). Measured on bunny under venice_sunset,
// glossy, 16 frames: 0.01 leaves 0.85 % RMS against 0.81 % for 1e-4 (and 1.64 % unrefined) at
// about half the extra cost; selecting by the widened light's own value instead skews the mean.
constexpr double kLightRefineShare = 0.01;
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

// (F) form with `count` BRDF-lobe samples, point i = samplePoint(first + i, scramble). `filtered`
// uses the GPU's explicit lod for the (accumulationIndex + 1) count samples the accumulated mean
// holds after this frame (the filter narrows as frames accumulate); false looks every sample up
// at lod 0 (the unfiltered map, the function the (J) cross-check integrates).
glm::dvec3 forwardEnvironment(const Surface& s, const MaterialParams& m, const MipChain& environment,
                              const glm::dmat3& viewToWorld, int count, glm::uvec2 scramble, bool filtered = true,
                              uint32_t accumulationIndex = 0);

// Piecewise-constant importance-sampling density over the texels of a lat-long map,
// proportional to (luminance + 1% of the mean luminance) times the texel's solid angle; the
// floor keeps the density positive everywhere, so the estimator stays unbiased for lookups
// that blur (bilinear) across dark texels.
class EnvironmentDistribution {
public:
    explicit EnvironmentDistribution(const ImageRGBA32F& map);
    struct Sample {
        glm::dvec2 uv;
        double pdf;  // per steradian
    };
    // Inverts the marginal (rows) and conditional (columns) CDFs continuously from xi in [0, 1)^2.
    Sample sample(glm::dvec2 xi) const;
    // The density sample() draws uv with, per steradian (O(1): two differences of each CDF).
    double pdf(glm::dvec2 uv) const;

    uint32_t width() const { return width_; }
    uint32_t height() const { return height_; }
    // The tables lighting.comp reads densities from (as floats): the marginal CDF over rows (height + 1
    // entries, rows weighted by sin(theta)), then each row's conditional CDF (width + 1).
    const std::vector<double>& marginal() const { return marginal_; }
    const std::vector<double>& conditional() const { return conditional_; }

private:
    uint32_t width_, height_;
    std::vector<double> marginal_;     // height + 1 entries
    std::vector<double> conditional_;  // height rows of width + 1 entries
};

// The `form` parameter: how the environment term is estimated (the mirror ignores it).
enum class EnvironmentForm : int32_t { Forward = 0, Jacobian = 1, Mis = 2 };

// The environment sample pool (docs/lighting.md, "Environment sample pool"): the directions
// drawn from the tables are drawn once per frame for all pixels, kPoolGroups x kPoolFrames blocks
// of n, entry j the distribution's sample at samplePoint(j, poolScramble); each pixel reads one
// block. Drawing per pixel (two guided CDF searches of dependent reads, a lat-long direction and
// a texture fetch) cost more than everything else the sample does. A pixel's group is fixed by
// its scramble and it steps through the group's kPoolFrames blocks in consecutive frames: the
// kPoolFrames n consecutive points of the sequence (a (0, m, 2)-net when that is a power of 2)
// that the per-pixel sequence gave it; the pool is redrawn every kPoolFrames frames.
constexpr uint32_t kPoolGroups = 16;
constexpr uint32_t kPoolFrames = 16;
// One pool entry, world space: L_i = radiance(uv), the map's level 0 at lod 0 as the GPU
// samples it; pdf 0 for a sample that landed on a pole (no solid angle), which contributes nothing.
struct EnvironmentPoolSample {
    glm::dvec3 direction;
    double pdf;
    glm::dvec3 radiance;
};
EnvironmentPoolSample environmentPoolSample(const EnvironmentDistribution& distribution, uint32_t index, glm::uvec2 poolScramble,
                                            const std::function<glm::dvec3(glm::dvec2 uv)>& radiance);
// The pool's scramble in frame `accumulationIndex` of an accumulation that started at frame
// number `firstFrame` (the frame itself when not accumulating), for the node's `seed` offset:
// one pool per kPoolFrames frames of an accumulation, and, for frames that each start anew (a
// moving camera, accumulation off), one per kPoolFrames frame numbers (firstFrame /
// kPoolFrames), so that the host does not redraw the pool every frame. Different seed offsets
// give different pools: renders with different seeds stay independent.
glm::uvec2 environmentPoolScramble(uint32_t seedOffset, uint32_t firstFrame, uint32_t accumulationIndex);
// The block (entries block n .. block n + n - 1) a pixel of scramble `scramble` (pixelScramble)
// reads in frame `accumulationIndex`: with h a hash of the scramble (independent of the BRDF
// points), group h.x mod kPoolGroups, its block (h.y + accumulationIndex) mod kPoolFrames.
uint32_t environmentPoolBlock(glm::uvec2 scramble, uint32_t accumulationIndex);

// (J) form: L' = Integral rho(e, W^-1(l')) <n . W^-1(l')> L_i(l') J dl' with the `count` l' of
// the pixel's pool block (environmentPoolBlock), L_i the map's level 0 at lod 0.
glm::dvec3 jacobianEnvironment(const Surface& s, const MaterialParams& m, const MipChain& environment,
                               const EnvironmentDistribution& distribution, const glm::dmat3& viewToWorld, int count,
                               glm::uvec2 scramble, glm::uvec2 poolScramble, uint32_t accumulationIndex = 0);

// How the MIS form splits `count` samples: floor(count / 2) from the BRDF lobe and the rest from
// the environment; for the materials with the control variate (Lambert, toon) all from the
// environment, which estimates what the control variate misses best (docs/lighting.md).
struct MisSampleCounts {
    int brdf, environment;
};
MisSampleCounts misSampleCounts(int count, const MaterialParams& m);

// The MIS form's control variate (docs/lighting.md, "The filtered map as a control variate"):
// h(l') = weight (m + 1) / (2 pi) sum_j w_j max(a_j . l', 0)^m L_i(l'), whose integral
// weight sum_j w_j P_m(a_j) is read from the cosine-power map (environmentCosinePower) of what is
// integrated, so the samples estimate only g - h: unbiased for any h. Lambert and toon: the
// unwarped cosine lobe (one tap a = n, m = 1, weight beta albedo), Lambert's integrand exactly
// when unwarped. Glossy: the image under the warp of the Phong lobe about r, where the warped
// integrand g(l') = rho <n.l> N(l) J(l') L_i(l') lies, as kControlTaps round lobes of exponent
// m = controlExponent along its major axis about W(r) (the secants of the warp either side of r
// give the axis and its stretch; the taps' spread supplies the major axis's variance beyond
// their own), weighted (1, 4, 6, 4, 1) / 16, with g's integral over the lobe, weight =
// beta albedo <n.r>+ N(r): unwarped, one Phong lobe about r, the integrand itself seen head-on
// (r = n) for exponent m - 1. beta = controlVariateWeight.
constexpr double kGlossyControlFalloff = 1.0;
constexpr int kControlTaps = 5;
constexpr std::array<double, kControlTaps> kControlTapWeights{0.0625, 0.25, 0.375, 0.25, 0.0625};
struct ControlVariate {
    glm::dvec3 weight{0.0};
    int tapCount = 1;                             // 1 (Lambert, toon): taps[0] alone, weight 1
    std::array<glm::dvec3, kControlTaps> taps{};  // unit axes
    double exponent = 1.0;
};
// m of the material's control variate: 1 for Lambert and toon; for glossy the power of 2 nearest
// the exponent in log (1 .. kMaxCosinePowerExponent, so a map serves a range of exponents), 0 (no
// control variate) above sqrt(2) kMaxCosinePowerExponent and for the mirror.
int controlExponent(const MaterialParams& m);
// beta: 1 unwarped; shrinking with the warp that moves the integrand away from the unwarped lobe,
// exp(-(|ln lu| + |ln lv|) / 4) for the cosine lobe, exp(-k (|ln lu| + |ln lv|)) with a steeper k
// for the narrower Phong lobe (chosen by measurement, docs/lighting.md); 0 without a control variate.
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
// pixel's pool block (environmentPoolBlock).
glm::dvec3 misEnvironment(const Surface& s, const MaterialParams& m, const MipChain& environment,
                          const EnvironmentDistribution& distribution, const MipChain* filtered, const glm::dmat3& viewToWorld,
                          int count, glm::uvec2 scramble, glm::uvec2 poolScramble, uint32_t accumulationIndex = 0);
// How many environment samples per pixel a pool holds blocks of: the MIS form's share
// (misSampleCounts), the Jacobian form's `count`, 0 for the forward form and the mirror.
int environmentPoolBlockSize(EnvironmentForm form, int count, const MaterialParams& m);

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
};

// What lighting.comp writes at one pixel: RGB radiance, alpha 1 for a surface, 0 for the
// background (the environment at lod 0 along the view ray).
glm::dvec4 shadePixel(const LightingSettings& settings, const MipChain& environment, glm::ivec2 pixel, float depth,
                      glm::vec3 normal, glm::vec3 albedo, glm::vec4 curvature);

}  // namespace lw
