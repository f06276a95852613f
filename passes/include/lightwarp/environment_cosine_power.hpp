#pragma once
// The cosine-power-filtered radiance of an environment map (docs/lighting.md, "The filtered
// map as a control variate"): for every direction d of a lat-long grid,
//     P_m(d) = (m + 1) / (2 pi) Integral max(d . l, 0)^m L(l) dl,
// the kernel normalized to 1. P_1 = 1/pi Integral max(d . l, 0) L(l) dl is the irradiance I(d),
// the radiance a white Lambert surface facing d reflects. The MIS form subtracts a lobe of this
// shape from its samples and adds its integral back from this map (Lambert and toon: the cosine
// lobe about n, P_1; glossy: round lobes of exponent m along the warped mirror lobe, P_m).
#include <cstdint>

#include "lightwarp/image_io.hpp"

namespace lw {

// The exponents P_m is made for: powers of 2 up to this (narrower lobes need finer grids than the
// maps' detail supports cheaply).
constexpr int kMaxCosinePowerExponent = 256;
// The grid of P_m: height rows (width 2 height), fine enough for bilinear lookups of a lobe of
// angular radius ~ 1 / sqrt(m): 64 rows for m = 1, else 16 sqrt(m) rounded up to a power of 2, at
// least 128 (64 rows gave 3e-3 of error at m = 8 on smooth maps, 128 rows 1e-3).
uint32_t cosinePowerGridHeight(int exponent);

// P_m for m = `exponent` (1 .. kMaxCosinePowerExponent) on a cosinePowerGridHeight(m) lat-long grid
// (values at the texel centers rounded to half floats, the GPU's format; alpha 1), by quadrature
// over the same grid: each input cell is the mean of the map's bilinear lookups at k x k points
// inside it (k = max(4, ceil(map rows / grid rows))), the kernel (taps down to 1e-7 of its peak) is
// normalized to a discrete sum of 1, so a constant map stays exact. Read it with the sampler's
// bilinear rule.
ImageRGBA32F environmentCosinePower(const ImageRGBA32F& map, int exponent);
// P_1: the irradiance, 128 x 64.
inline ImageRGBA32F environmentIrradiance(const ImageRGBA32F& map) { return environmentCosinePower(map, 1); }

}  // namespace lw
