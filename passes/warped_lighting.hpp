#pragma once
// The WarpedLighting node (docs/lighting.md, docs/warp.md): reflected radiance with
// the lighting warped around each pixel by its view-centered curvature.
#include "lighting_pass.hpp"

namespace lw {

class WarpedLighting : public Node {
public:
    static const NodeTypeInfo& typeInfo();
    void setup(NodeSetup& setup) override;

private:
    void parameterSet(const ParamInfo&) override { pass_.parameterSet(*this); }
    bool changesGraph(const ParamInfo& param) const override { return pass_.changesGraph(param); }
    LightingPass pass_{/*warping=*/true};
};

}  // namespace lw
