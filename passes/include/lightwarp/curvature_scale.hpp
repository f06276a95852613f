#pragma once
// How the shape analysis reaches its analysis scale sigma (the `scale` parameter; exact rules in
// docs/shape_analysis.md): a number of diffusion passes, or two levels of the tensor pyramid
// blended. ShapeAnalysis builds its passes from these; the reference (lightwarp/reference/
// curvature.hpp) follows them.
#include <cstdint>

namespace lw {

// Level l and l+1 of the pyramid mixed as (1 - upperWeight) * lower + upperWeight * upper.
struct LevelBlend {
    int lower = 0;
    int upper = 0;
    double upperWeight = 0.0;
};

// Passes of diffusion for an analysis scale: k = round(2 sigma^2) (sigma = sqrt(k / 2)).
int diffusionPassesForSigma(double sigma);

// Highest pyramid level used for a width x height image: floor(log2(min side)) - 1, so the
// coarsest level is at least 2 pixels on each side (never below 0).
int topPyramidLevel(uint32_t width, uint32_t height);
// Analysis scale of pyramid level l, matched to diffusion: sigma_0 = 0 and
// sigma_l^2 = (5 * 4^l - 3) / 12 for l >= 1 (derivation in
// docs/shape_analysis.md).
double levelSigma(int level);
// The two levels around sigma, weights linear in sigma^2 (so the blended effective
// variance is sigma^2); clamped to level topLevel above its scale.
LevelBlend levelBlend(double sigma, int topLevel);

// How far, in full-resolution pixels, the curvature at a pixel depends on the G-buffer and on
// the image border (derivation in docs/tiling.md): the tensor's 4-neighbours (1), and per
// diffusion pass one more; for the blend of pyramid levels up to `level`, 5 * 2^(level - 1) + 1.
int diffusionReach(int passes);
int pyramidReach(int level);

}  // namespace lw
