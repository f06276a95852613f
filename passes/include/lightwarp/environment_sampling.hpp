#pragma once
// What the host draws and computes for the sampled environment forms of lighting.comp
// (docs/lighting.md): the map as the GPU's sampler reads it, the importance-sampling
// distribution over its texels, the frame's environment sample pool, and how the forms split
// their samples.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/glm.hpp>

#include "lightwarp/image_io.hpp"
#include "lightwarp/lighting_types.hpp"
#include "shared_constants.h"

namespace lw {

// The four texels that bilinear filtering at uv of a width x height image reads, and the
// fractions between them: v clamps to the edge, u repeats (`repeatU`, EnvironmentMap's sampler
// within a level) or clamps too (a lit sphere's).
struct BilinearFootprint {
    uint32_t x0, x1, y0, y1;
    double fx, fy;
};
inline BilinearFootprint bilinearFootprint(uint32_t width, uint32_t height, glm::dvec2 uv, bool repeatU) {
    const double x = uv.x * width - 0.5;
    const double y = uv.y * height - 0.5;
    const double x0 = std::floor(x);
    const double y0 = std::floor(y);
    const auto column = [&](double i) {
        const auto n = static_cast<int64_t>(width);
        if (!repeatU) return static_cast<uint32_t>(std::clamp(i, 0.0, double(width - 1)));
        return static_cast<uint32_t>(((static_cast<int64_t>(i) % n) + n) % n);
    };
    const auto row = [&](double j) { return static_cast<uint32_t>(std::clamp(j, 0.0, double(height - 1))); };
    return {column(x0), column(x0 + 1.0), row(y0), row(y0 + 1.0), x - x0, y - y0};
}

// Bilinear filtering over footprint f, texel(x, y) giving a texel's RGB.
template <class Texel>
glm::dvec3 bilinearAt(const BilinearFootprint& f, const Texel& texel) {
    return (1.0 - f.fx) * (1.0 - f.fy) * texel(f.x0, f.y0) + f.fx * (1.0 - f.fy) * texel(f.x1, f.y0) +
           (1.0 - f.fx) * f.fy * texel(f.x0, f.y1) + f.fx * f.fy * texel(f.x1, f.y1);
}

// Bilinear filtering at uv of a lat-long level (bilinearFootprint, u repeating).
template <class Texel>
glm::dvec3 latLongBilinear(uint32_t width, uint32_t height, glm::dvec2 uv, const Texel& texel) {
    return bilinearAt(bilinearFootprint(width, height, uv, true), texel);
}

// A mip chain as the GPU samples it, with EnvironmentMap's sampler emulated: textureLod with
// linear filtering inside a level (u repeats, v clamps to the edge) and linearly between
// floor(lod) and floor(lod) + 1, lod clamped to [0, levels - 1] (Vulkan 1.3, 16.6 and 16.8).
class MipChain {
public:
    explicit MipChain(std::vector<ImageRGBA32F> levels);

    glm::dvec3 sampleLod(glm::dvec2 uv, double lod) const;
    glm::dvec3 bilinear(uint32_t level, glm::dvec2 uv) const;
    uint32_t levels() const { return static_cast<uint32_t>(levels_.size()); }
    const ImageRGBA32F& level(uint32_t index) const { return levels_.at(index); }

private:
    std::vector<ImageRGBA32F> levels_;
};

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

// The environment sample pool (docs/lighting.md, "Environment sample pool"): the directions
// drawn from the tables are drawn once per frame for all pixels, kPoolGroups x kPoolFrames blocks
// of n, entry j the distribution's sample at samplePoint(j, poolScramble); each pixel reads one
// block. Drawing per pixel (two guided CDF searches of dependent reads, a lat-long direction and
// a texture fetch) cost more than everything else the sample does. A pixel's group is fixed by
// its scramble and it steps through the group's kPoolFrames blocks in consecutive frames
// (lw_poolBlock, reference::environmentPoolBlock): the kPoolFrames n consecutive points of the
// sequence (a (0, m, 2)-net when that is a power of 2) that the per-pixel sequence gave it; the
// pool is redrawn every kPoolFrames frames.
constexpr uint32_t kPoolGroups = LW_POOL_GROUPS;
constexpr uint32_t kPoolFrames = LW_POOL_FRAMES;
// What the block's hash mixes into the scramble, so that the block is independent of the BRDF points.
constexpr uint32_t kPoolBlockSalt = LW_POOL_BLOCK_SALT;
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

// How the MIS form splits `count` samples: floor(count / 2) from the BRDF lobe and the rest from
// the environment; for the materials with the control variate (Lambert, toon) all from the
// environment, which estimates what the control variate misses best (docs/lighting.md).
struct MisSampleCounts {
    int brdf, environment;
};
MisSampleCounts misSampleCounts(int count, const MaterialParams& m);
// How many environment samples per pixel a pool holds blocks of: the MIS form's share
// (misSampleCounts), the Jacobian form's `count`, 0 for the forward form and the mirror.
int environmentPoolBlockSize(EnvironmentForm form, int count, const MaterialParams& m);

// m of the material's control variate (reference::controlVariate), the cosine-power map
// (environmentCosinePower) the MIS form reads its integral from: 1 for Lambert and toon; for
// glossy the power of 2 nearest the exponent in log (1 .. kMaxCosinePowerExponent, so a map
// serves a range of exponents), 0 (no control variate) above sqrt(2) kMaxCosinePowerExponent and
// for the mirror.
int controlExponent(const MaterialParams& m);

}  // namespace lw
