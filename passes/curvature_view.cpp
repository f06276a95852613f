#include "curvature_view.hpp"

#include <string>

#include "lightwarp/render_graph.hpp"

namespace lw {

namespace {

// Push-constant block of shaders/curvature_view.comp.
struct ViewConstants {
    float range;
    uint32_t glyphs;
    int32_t glyphSpacing;
};
HostBlockLayouts viewLayouts() { return {LW_HOST_LAYOUT(ViewConstants, range, glyphs, glyphSpacing), {}}; }

}  // namespace

const NodeTypeInfo& CurvatureView::typeInfo() {
    static const NodeTypeInfo info{
        "CurvatureView",
        "Colour view of a curvature image: convex warm, concave cool, optional principal-direction glyphs",
        {{"curvature", SlotKind::Image, "ShapeAnalysis output (kappa_u, kappa_v, u.x, u.y)"}},
        {{"color", SlotKind::Image, "RGBA16F linear colour"}},
        {{"range", ParamType::Float, 0.05, 1e-5, 10.0, {}, "curvature in 1/px shown at full tint", false},
         {"glyphs", ParamType::Bool, false, {}, {}, {}, "draw principal-direction glyphs", false},
         {"glyph_spacing", ParamType::Int, 16, 4.0, 256.0, {}, "glyph grid cell size in pixels", false}},
    };
    return info;
}

void CurvatureView::setup(NodeSetup& setup) {
    if (!nearest_.handle()) nearest_ = Sampler(setup.context(), false, false, name() + "/nearest");
    if (!pipeline_)
        pipeline_ = std::make_unique<ComputePipeline>(setup.context(), setup.compiler(), "curvature_view.comp", viewLayouts());
    const std::string curvature = setup.input("curvature");
    const std::string color = setup.output("color");
    setup.graph().addPass(setup.scoped(), PassQueue::Compute, [&](PassBuilder& b) {
        b.cacheWhileUnchanged(parameterState());
        const ImageHandle curvatureImage = b.readImage(curvature, ResourceUse::SampledRead);
        const ImageHandle colorImage =
            b.createImage(color, {ImageSize::relative(1.0f), VK_FORMAT_R16G16B16A16_SFLOAT}, ResourceUse::StorageWrite);
        return [this, curvatureImage, colorImage, nodeLabel = label()](PassContext& ctx) {
            ctx.requireOutputExtent(curvatureImage, nodeLabel);
            const Image& target = ctx.image(colorImage);
            pipeline_->dispatch(
                ctx.cmd(), ctx.descriptors(),
                {ctx.sampledImage("curvature", curvatureImage, nearest_.handle()), ctx.storageImage("color", colorImage)},
                ViewConstants{float(param<double>("range")), param<bool>("glyphs") ? 1u : 0u, param<int>("glyph_spacing")},
                target.width(), target.height());
        };
    });
}

LW_REGISTER_NODE(CurvatureView)

}  // namespace lw
