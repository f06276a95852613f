#pragma once
// RadianceScaling node: radiance scaling (Vergne et al., I3D 2010) as MeshLab's filter computes
// it at the finest scale (docs/techniques.md, lightwarp/radiance_scaling.hpp). From the
// G-buffer's `normal`, `depth` and `albedo`, and with `curvature_source` = analysis the mean
// curvature of a ShapeAnalysis `curvature`, output `color` (RGBA32F linear, alpha coverage):
// Lambert shading of one directional light scaled by sigma(s, c), the `color` input's
// radiance scaled by sigma at its exposed luminance (display = radiance, the `exposure`
// input optional), the lit spheres scaled (procedural, or images from `convex_sphere` and
// `concave_sphere` files), or the coloured or grey curvature descriptor. Background pixels are
// 0, or the `color` input's with display = radiance.
#include <array>
#include <memory>

#include "lightwarp/lit_sphere.hpp"
#include "lightwarp/node.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

class RadianceScaling : public Node {
public:
    static const NodeTypeInfo& typeInfo();
    void setup(NodeSetup& setup) override;

private:
    // One per shader variant (curvature source, colour input, exposure input, sphere images),
    // made on first use.
    std::array<std::unique_ptr<ComputePipeline>, 16> pipelines_;
    Sampler nearest_;
    LitSpheres spheres_;
};

}  // namespace lw
