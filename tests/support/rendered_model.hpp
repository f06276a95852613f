#pragma once
// A built-in model rendered through a node graph (GBuffer -> a screen-space node), read back
// as one value per pixel away from the silhouette, and the sign check of a curvature measure
// on the sphere (convex everywhere) and the bowl.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "lightwarp/context.hpp"
#include "lightwarp/node_graph.hpp"
#include "lightwarp/shader.hpp"

namespace lw::test {

struct RenderedValues {
    std::vector<double> values;  // per pixel, NaN where not counted
    uint32_t width, height;
};

// `model` (makeProceduralModel) framed in perspective and rendered through `nodes` at
// 160 x 120; value(texel of `valueOutput`, texel of `coverageOutput`) at the pixels whose
// 7 x 7 neighbourhood is all `covered` (texel of `coverageOutput`).
RenderedValues renderModel(Context& context, ShaderCompiler& compiler, const NodeGraph& nodes, const char* model,
                           const std::string& valueOutput, const std::string& coverageOutput,
                           const std::function<bool(const glm::vec4& coverage)>& covered,
                           const std::function<double(const glm::vec4& value, const glm::vec4& coverage)>& value);

// Expects the sphere's counted values above `flat` (convex everywhere) and, inside the bowl,
// those below it (concave everywhere); prints their extremes as "<prefix>sphere: ... lowest
// <quantity> ...". The bowl's rim shows its outside (convex): only its inside counts, within
// half the bowl's image radius of its centre.
void expectConvexSphereAndConcaveBowl(const RenderedValues& sphere, const RenderedValues& bowl, double flat,
                                      const std::string& prefix, const std::string& quantity);

}  // namespace lw::test
