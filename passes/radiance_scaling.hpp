#pragma once
// RadianceScaling node: radiance scaling (Vergne et al., I3D 2010) as MeshLab's filter computes
// it at the finest scale (docs/techniques.md, lightwarp/radiance_scaling.hpp). From the
// G-buffer's `normal`, `depth` and `albedo`, and with `curvature_source` = analysis the mean
// curvature of a ShapeAnalysis `curvature`, output `color` (RGBA32F linear, alpha coverage):
// Lambert shading of one directional light scaled by sigma(s, c), the `color` input's
// radiance scaled by sigma at its exposed luminance (display = radiance, the `exposure`
// input optional), the lit spheres scaled (procedural, or images from `convex_sphere` and
// `concave_sphere` files), or the coloured or grey curvature descriptor. Background pixels are 0, or the `color` input's with display = radiance.
#include <array>
#include <map>
#include <memory>
#include <string>

#include "lightwarp/node.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

class RadianceScaling : public Node {
public:
    static const NodeTypeInfo& typeInfo();
    void setup(NodeSetup& setup) override;

private:
    // The lit-sphere image of parameter `param` (a file, or the procedural sphere `convex` names
    // when the parameter is empty), loaded once per path and kept while the node lives: a
    // rebuilt graph may be declared while frames that read the previous one are in flight.
    const Image& sphereImage(const Context& context, const std::string& param, bool convex);

    // One per shader variant (curvature source, colour input, exposure input, sphere images),
    // made on first use.
    std::array<std::unique_ptr<ComputePipeline>, 16> pipelines_;
    Sampler nearest_, sphereSampler_;
    std::map<std::string, Image> sphereImages_;
};

}  // namespace lw
