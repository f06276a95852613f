#pragma once
// ShapeAnalysis node: the view-centered curvature tensor of the G-buffer at
// analysis scale `scale` (METHOD section 2; exact algorithm in
// docs/shape_analysis.md, CPU twin in lw::reference). Output `curvature`
// (RGBA32F): kappa_u, kappa_v, u.x, u.y; 0 on the background and on flagged
// pixels (covered, no connected neighbour: u = 0).
//
// Both methods start with "<node>/tensor", the finite-difference tensor of the
// G-buffer, and smooth that tensor (never s), which keeps a linear s exact up
// to every contour. method = diffusion: k passes "<node>/diffuse1..k" of the
// edge-aware binomial kernel (k = `passes`, or round(2 scale^2) when passes =
// 0); the last one (or the tensor pass when k = 0) writes the curvature. method
// = pyramid: every level of the edge-aware tensor pyramid is built every frame
// ("<node>/downsampleL"), then "<node>/blend" mixes the two levels around
// `scale`: the cost is nearly flat in scale, and a scale change is only a push
// constant.
#include <array>
#include <memory>
#include <optional>
#include <string>

#include "lightwarp/node.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

class PassContext;

class ShapeAnalysis : public Node {
public:
    static const NodeTypeInfo& typeInfo();
    void setup(NodeSetup& setup) override;
    // `scale` recompiles only for diffusion with passes = 0 (it sets the pass count).
    bool changesGraph(const ParamInfo& param) const override;
    // The reach of the scale's passes; the pyramid's tiles are aligned to the coarsest level
    // the blend reads and hold it (docs/tiling.md).
    std::optional<TileFootprint> tileFootprint(uint32_t width, uint32_t height) const override;

private:
    void createPipelines(NodeSetup& setup);
    void setupDiffusion(NodeSetup& setup);
    void setupPyramid(NodeSetup& setup);
    // "<node>/tensor": the G-buffer's tensor into `result` (or its curvature);
    // returns result.
    std::string addTensorPass(NodeSetup& setup, const std::string& result, bool outputCurvature);
    // `passes`, or round(2 scale^2) when it is 0.
    int diffusionPasses() const;
    float depthThreshold() const;
    // The G-buffer inputs must have the graph's output extent.
    void checkInputs(const PassContext& ctx, ImageHandle normal, ImageHandle depth) const;

    enum Kernel { Diffuse, DiffuseToCurvature, Tensor, TensorToCurvature, Downsample, UpsampleBlend, KernelCount };
    std::array<std::unique_ptr<ComputePipeline>, KernelCount> pipelines_;
    Sampler nearest_;
};

}  // namespace lw
