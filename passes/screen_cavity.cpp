#include "screen_cavity.hpp"

#include <string>

#include "lightwarp/cavity.hpp"
#include "lightwarp/enhancement_target.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {

namespace {

// Push-constant block of shaders/screen_cavity.comp.
struct CavityConstants {
    float ridgeControl;
    float valleyControl;
    int32_t offset;
    float depthEdge;
};
HostBlockLayouts cavityLayouts() { return {LW_HOST_LAYOUT(CavityConstants, ridgeControl, valleyControl, offset, depthEdge), {}}; }

}  // namespace

const NodeTypeInfo& ScreenCavity::typeInfo() {
    static const NodeTypeInfo info{
        "ScreenCavity",
        "Blender Workbench's screen-space cavity: the colour scaled by the curvature of neighbouring normals",
        {{"normal", SlotKind::Image, "G-buffer normal (view space, w coverage)"},
         {"depth", SlotKind::Image, "G-buffer linear depth"},
         {"color", SlotKind::Image, "linear colour to shade"}},
        {{"color", SlotKind::Image, "RGBA32F linear colour"}},
        {{"ridge", ParamType::Float, 1.0, 0.0, 2.0, {}, "ridge factor: convex curvature saturates at ridge^2", false},
         {"valley", ParamType::Float, 1.0, 0.0, 2.0, {}, "valley factor: concave curvature saturates at valley^2 / 1.4", false},
         {"offset", ParamType::Int, 1, 1.0, 16.0, {}, "pixels to the neighbours (Blender: 1 x the UI scale)", false},
         {"depth_edge", ParamType::Float, 0.05, 0.001, 1.0, {}, "relative depth jump that separates two surfaces", false},
         targetContrastParam()},
    };
    return info;
}

void ScreenCavity::setup(NodeSetup& setup) {
    if (!nearest_.handle()) nearest_ = Sampler(setup.context(), false, false, name() + "/nearest");
    if (!pipeline_)
        pipeline_ = std::make_unique<ComputePipeline>(setup.context(), setup.compiler(), "screen_cavity.comp", cavityLayouts());
    const std::string normal = setup.input("normal");
    const std::string depth = setup.input("depth");
    const std::string color = setup.input("color");
    const std::string result = setup.output("color");
    setup.graph().addPass(setup.scoped(), PassQueue::Compute, [&](PassBuilder& b) {
        b.cacheWhileUnchanged(parameterState());
        const ImageHandle normalImage = b.readImage(normal, ResourceUse::SampledRead);
        const ImageHandle depthImage = b.readImage(depth, ResourceUse::SampledRead);
        const ImageHandle colorImage = b.readImage(color, ResourceUse::SampledRead);
        const ImageHandle resultImage =
            b.createImage(result, {ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT}, ResourceUse::StorageWrite);
        return [this, normalImage, depthImage, colorImage, resultImage, nodeLabel = label()](PassContext& ctx) {
            for (const ImageHandle input : {normalImage, depthImage, colorImage}) ctx.requireOutputExtent(input, nodeLabel);
            const Image& target = ctx.image(resultImage);
            const VkSampler sampler = nearest_.handle();
            pipeline_->dispatch(ctx.cmd(), ctx.descriptors(),
                                {ctx.sampledImage("normal", normalImage, sampler), ctx.sampledImage("depth", depthImage, sampler),
                                 ctx.sampledImage("color", colorImage, sampler), ctx.storageImage("result", resultImage)},
                                CavityConstants{cavityRidgeControl(float(param<double>("ridge"))),
                                                cavityValleyControl(float(param<double>("valley"))), param<int>("offset"),
                                                float(param<double>("depth_edge"))},
                                target.width(), target.height());
        };
    });
}

LW_REGISTER_NODE(ScreenCavity)

}  // namespace lw
