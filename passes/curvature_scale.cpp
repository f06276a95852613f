#include "lightwarp/curvature_scale.hpp"

#include <algorithm>
#include <cmath>

#include "lightwarp/error.hpp"

namespace lw {

int diffusionPassesForSigma(double sigma) {
    if (!(sigma >= 0.0)) throw Error("diffusionPassesForSigma: sigma must be >= 0");
    return int(std::lround(2.0 * sigma * sigma));
}

int topPyramidLevel(uint32_t width, uint32_t height) {
    const uint32_t side = std::min(width, height);
    int level = 0;
    while ((side >> (level + 2)) != 0) ++level;
    return level;
}

double levelSigma(int level) {
    if (level <= 0) return 0.0;
    return std::sqrt((5.0 * std::ldexp(1.0, 2 * level) - 3.0) / 12.0);
}

LevelBlend levelBlend(double sigma, int topLevel) {
    if (!(sigma >= 0.0)) throw Error("levelBlend: sigma must be >= 0");
    if (topLevel <= 0) return {0, 0, 0.0};
    if (sigma >= levelSigma(topLevel)) return {topLevel, topLevel, 0.0};
    int lower = 0;
    while (levelSigma(lower + 1) <= sigma) ++lower;
    const double lowerVariance = levelSigma(lower) * levelSigma(lower);
    const double upperVariance = levelSigma(lower + 1) * levelSigma(lower + 1);
    return {lower, lower + 1, (sigma * sigma - lowerVariance) / (upperVariance - lowerVariance)};
}

int diffusionReach(int passes) { return 1 + passes; }

int pyramidReach(int level) {
    // A level-l cell averages children reaching 2^(l-1) past its own pixels, so through the
    // chain it reaches 2^l - 1 tensors (2^l G-buffer pixels) past them; the blend's bilinear
    // taps at a pixel are cells within 1.5 * 2^l of it.
    if (level <= 0) return 1;
    return 5 * (1 << (level - 1)) + 1;
}

}  // namespace lw
