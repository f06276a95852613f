#pragma once
// The cosine-filtered radiance of an environment map (docs/lighting.md, "The irradiance as a
// control variate"): for every direction d of a lat-long grid,
//     I(d) = 1/pi Integral max(d . l, 0) L(l) dl,
// the radiance a white Lambert surface facing d reflects. The MIS form subtracts the unwarped
// Lambert lobe's integrand from its samples and adds its integral back from this map.
#include <cstdint>

#include "lightwarp/image_io.hpp"

namespace lw {

constexpr uint32_t kIrradianceWidth = 128;
constexpr uint32_t kIrradianceHeight = 64;

// I on a kIrradianceWidth x kIrradianceHeight lat-long grid (values at the texel centers rounded
// to half floats, the GPU's format; alpha 1), by quadrature over the same grid: each input cell is the mean of the map's bilinear
// lookups at k x k points inside it (k = ceil(map rows / grid rows)), and the kernel's discrete sum
// is normalized to 1, so a constant map stays exact. Read it with the sampler's bilinear rule.
ImageRGBA32F environmentIrradiance(const ImageRGBA32F& map);

}  // namespace lw
