#pragma once
// The split of an environment map into a bounded residual and K directional lights
// (docs/lighting.md, "Environment lights"): every texel brighter than the threshold T keeps
// luminance T in the residual (its color unchanged) and gives the rest, the excess, to the
// lights; the excess texels are clustered by median cut over their power, and each cluster
// becomes one directional light at its power centroid carrying the cluster's whole power.
// The residual is sampled by the environment estimators, the lights are evaluated exactly
// per pixel like the delta lights, and residual + lights conserve the map's power exactly.
#include <vector>

#include <glm/glm.hpp>

#include "lightwarp/image_io.hpp"
#include "shared_constants.h"

namespace lw {

// T = kEnvironmentThresholdFactor x the map's mean luminance over the sphere. Measured
// (docs/lighting.md, "A lower threshold"): with the control variates and the material's light
// count, 0.7 beats 2, 1 and 0.5 (0.5: Lambert's bias after 16 frames under venice_sunset).
constexpr double kEnvironmentThresholdFactor = 0.7;

// The mean luminance over the sphere (texels weighted by their solid angle) of a lat-long map.
double environmentMeanLuminance(const ImageRGBA32F& map);
// Solid angle of a texel of row y: (2 pi / w) (pi / h) sin(pi (y + 1/2) / h).
double latLongTexelSolidAngle(uint32_t width, uint32_t height, uint32_t y);

// min(L, T) per texel by luminance: a texel above T is scaled to luminance T (alpha kept).
ImageRGBA32F environmentResidual(const ImageRGBA32F& map, double threshold);

// A directional light of the excess, world space: `direction` the unit power centroid of its
// texels, `irradiance` (RGB) the sum over its texels of excess radiance x solid angle.
// `spread` is the luminance-power-weighted mean of |d - direction|^2 over the cluster's texel
// directions d (~ its squared angular radius): for a function g on the sphere whose
// radially constant extension has a Hessian bounded by M, replacing the cluster by the light
// errs by at most M/2 x power x spread (the first-order term vanishes at the centroid).
struct EnvironmentLight {
    glm::dvec3 direction{0.0, 1.0, 0.0};
    glm::dvec3 irradiance{0.0};
    double spread = 0.0;
};

// Sub-lights per environment light: its cluster cut into this many by the same median cut
// (docs/lighting.md, "Refined lights"). A glossy lobe narrow against a light's cluster weighs its
// sub-lights instead.
constexpr int kEnvironmentLightChildren = LW_LIGHT_CHILDREN;

// At most `count` lights of the excess max(L - T, 0) (fewer when fewer excess texels), by
// median cut: the cluster with the largest power x spread is split at the power median along
// the axis of its largest spread, until `count` clusters. `children` holds
// kEnvironmentLightChildren per light, children[k i .. k i + k - 1] the parts of lights[i]'s
// cluster by the same cut (the places of a cluster with fewer texels carry no power): each
// light's children carry exactly its power.
struct EnvironmentLights {
    std::vector<EnvironmentLight> lights;
    std::vector<EnvironmentLight> children;
};
EnvironmentLights environmentLights(const ImageRGBA32F& map, double threshold, int count);

}  // namespace lw
