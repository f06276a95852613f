#pragma once
// The Shade node (docs/lighting.md): unwarped reflected radiance of delta lights and the
// environment over the G-buffer. It runs the WarpedLighting shader with warping off.
#include "lighting_pass.hpp"

namespace lw {

class Shade : public Node {
public:
    static const NodeTypeInfo& typeInfo();
    void setup(NodeSetup& setup) override;

private:
    void parameterSet(const ParamInfo&) override { pass_.parameterSet(*this); }
    bool changesGraph(const ParamInfo& param) const override { return pass_.changesGraph(param); }
    // Per pixel: the G-buffer at its own pixel, the view through ImageWindow.
    std::optional<TileFootprint> tileFootprint(uint32_t, uint32_t) const override { return TileFootprint{}; }
    LightingPass pass_{/*warping=*/false};
};

}  // namespace lw
