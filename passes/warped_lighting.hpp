#pragma once
// The WarpedLighting node (docs/lighting.md; METHOD.md section 3): reflected radiance with
// the lighting warped around each pixel by its view-centered curvature.
#include "lighting_pass.hpp"

namespace lw {

class WarpedLighting : public Node {
public:
    static const NodeTypeInfo& typeInfo();
    void setup(NodeSetup& setup) override;

private:
    LightingPass pass_;
};

}  // namespace lw
