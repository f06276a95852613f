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
    // Per pixel: the curvature and G-buffer at its own pixel, the view through ImageWindow.
    std::optional<TileFootprint> tileFootprint(uint32_t, uint32_t) const override { return TileFootprint{}; }
    LightingPass pass_{/*warping=*/true};
};

}  // namespace lw
