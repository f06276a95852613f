#pragma once
// Lit-sphere (MatCap) pictures as the GPU reads them (docs/techniques.md, docs/lighting.md): a
// square image of a shaded sphere, its centre the normal (0, 0, 1), its top edge n.y = 1, row 0
// at the top, read at uv = m.xy / 2 + 1/2 with linear filtering clamped at the edges. Used by
// RadianceScaling's lit_sphere display and the lighting pass's lit_sphere material.
#include <map>
#include <string>

#include "lightwarp/image_io.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

class Context;

// A lit-sphere picture from `path`, linear after decoding. Throws lw::Error starting with
// `what` (the node and its parameter) for a file that cannot be read, is larger than 8192 x
// 8192, is not square or holds a non-finite colour.
ImageRGBA32F loadLitSphere(const std::string& path, const std::string& what);

// Lit-sphere pictures on the GPU (RGBA16F, alpha 1), each loaded and uploaded once per file
// name, the procedural clay spheres (radianceConvexSphere, radianceConcaveSphere, drawn at 256 x
// 256) once each, and kept while the owner lives: a rebuilt graph may be declared while frames
// that read a previous picture are in flight. With the sampler they are read with (linear,
// clamped at the edges).
class LitSpheres {
public:
    // The picture of `path`, or the procedural convex or concave sphere when it is empty, in
    // VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL; errors start with `what` (loadLitSphere).
    const Image& picture(const Context& context, const std::string& path, bool convex, const std::string& what);
    const Sampler& sampler(const Context& context);

private:
    std::map<std::string, Image> pictures_;  // by file name, or "procedural convex|concave"
    Sampler sampler_;
};

}  // namespace lw
