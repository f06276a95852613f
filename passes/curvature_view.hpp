#pragma once
// CurvatureView node: a colour view of ShapeAnalysis's `curvature` for inspection.
// Output `color` is RGBA16F linear, like a lit image, so it can go through ToneMap or be
// written as EXR: flat surfaces 0.18 grey, convex warm (orange), concave cool (blue),
// each principal curvature contributing half of the tint at |kappa| >= `range` (1/px);
// saddles mix both. Background and flagged pixels are 0 (alpha 0). With `glyphs`, white
// segments along the principal direction u, one per `glyph_spacing` cell, their length
// growing with |kappa_u| / range.
#include <memory>

#include "lightwarp/node.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

class CurvatureView : public Node {
public:
    static const NodeTypeInfo& typeInfo();
    void setup(NodeSetup& setup) override;

private:
    std::unique_ptr<ComputePipeline> pipeline_;
    Sampler nearest_;
};

}  // namespace lw
