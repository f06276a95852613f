#pragma once
// ScreenCavity node: Blender Workbench's screen-space cavity ("screen" curvature) on a lit
// image (docs/techniques.md). From the G-buffer's view-space normals `offset` pixels up, down,
// right and left, d = (n_up.y - n_down.y) + (n_right.x - n_left.x), softly clamped by the
// `ridge` and `valley` factors (lightwarp/cavity.hpp); output `color` (RGBA32F linear) is the
// input's rgb times clamp(1 + curvature, 0, 4), alpha kept. The curvature is 0 over the
// background and where a neighbour is uncovered, outside the image or across a depth edge (a
// relative jump of `depth_edge`): the G-buffer has no object ids, which Blender tests instead.
#include <memory>

#include "lightwarp/node.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

class ScreenCavity : public Node {
public:
    static const NodeTypeInfo& typeInfo();
    void setup(NodeSetup& setup) override;

private:
    std::unique_ptr<ComputePipeline> pipeline_;
    Sampler nearest_;
};

}  // namespace lw
