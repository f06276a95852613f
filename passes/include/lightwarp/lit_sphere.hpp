#pragma once
// Lit-sphere (MatCap) pictures as the GPU reads them (docs/techniques.md, docs/lighting.md): a
// square image of a shaded sphere, its centre the normal (0, 0, 1), its top edge n.y = 1, row 0
// at the top, read at uv = m.xy / 2 + 1/2 with linear filtering clamped at the edges. Used by
// RadianceScaling's lit_sphere display and the lighting pass's lit_sphere material.
#include <string>

#include "lightwarp/image_io.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

class Context;

// The procedural clay spheres (radianceConvexSphere, radianceConcaveSphere) drawn at 256 x 256.
ImageRGBA32F proceduralLitSphere(bool convex);

// A lit-sphere picture from `path`, linear after decoding. Throws lw::Error starting with
// `what` (the node and its parameter) for a file that cannot be read, is larger than 8192 x
// 8192, is not square or holds a non-finite colour.
ImageRGBA32F loadLitSphere(const std::string& path, const std::string& what);

// `pixels` as an RGBA16F sampled image (alpha 1), in VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL.
Image uploadLitSphere(const Context& context, const ImageRGBA32F& pixels, const std::string& name);

// The sampler a lit sphere is read with: linear, clamped at the edges.
Sampler litSphereSampler(const Context& context, const std::string& name);

}  // namespace lw
