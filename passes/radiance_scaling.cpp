#include "radiance_scaling.hpp"

#include <array>
#include <string>

#include <glm/geometric.hpp>
#include <glm/vec4.hpp>

#include "lightwarp/error.hpp"
#include "lightwarp/radiance_scaling.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {

namespace {

// Push-constant block of shaders/radiance_scaling.comp.
struct RadianceConstants {
    glm::vec4 light;  // xyz: unit direction, w: intensity
    float enhancement;
    float analysisScale;
    int32_t display;
    uint32_t invert;
    uint32_t doubleSided;
};
HostBlockLayouts radianceLayouts() {
    return {LW_HOST_LAYOUT(RadianceConstants, light, enhancement, analysisScale, display, invert, doubleSided), {}};
}

RadianceDisplay displayNamed(const std::string& name) {
    if (name == "descriptor_color") return RadianceDisplay::ColorDescriptor;
    if (name == "descriptor_grey") return RadianceDisplay::GreyDescriptor;
    return RadianceDisplay::Lambert;
}

}  // namespace

const NodeTypeInfo& RadianceScaling::typeInfo() {
    static const NodeTypeInfo info{
        "RadianceScaling",
        "Radiance scaling as MeshLab computes it: Lambert shading scaled by a function of curvature and the shading value",
        {{"normal", SlotKind::Image, "G-buffer normal (view space, w coverage)"},
         {"depth", SlotKind::Image, "G-buffer linear depth"},
         {"albedo", SlotKind::Image, "G-buffer linear base colour (rgb)"},
         {"curvature", SlotKind::Image, "ShapeAnalysis output (kappa_u, kappa_v, u.x, u.y), for curvature_source = analysis",
          /*optional=*/true}},
        {{"color", SlotKind::Image, "RGBA32F linear colour, alpha coverage"}},
        {{"enhancement", ParamType::Float, 0.5, 0.0, 1.0, {}, "strength e: c = tanh(c0 * 15 e / 3.11622)", false},
         {"invert", ParamType::Bool, false, {}, {}, {}, "flip the curvature's sign (concave brightened)", false},
         {"display",
          ParamType::Enum,
          "lambert",
          {},
          {},
          {"lambert", "descriptor_color", "descriptor_grey"},
          "scaled Lambert shading, or the curvature as colours (convex blue, concave red) or grey",
          false},
         {"double_sided", ParamType::Bool, false, {}, {}, {}, "shade with |n.l| instead of max(n.l, 0)", false},
         // Slightly above-left of the eye: s then spans 0..1 over a shape, so that the scaling
         // brightens highlights and darkens shades; a pure headlight puts s ~ 1 everywhere.
         {"light", ParamType::Vec3, {-0.3, 0.3, 1.0}, {}, {}, {}, "direction to the light, view space (normalized)", false},
         {"light_intensity", ParamType::Float, 1.0, 0.0, 1000.0, {}, "radiance of the light", false},
         {"curvature_source",
          ParamType::Enum,
          "gradient",
          {},
          {},
          {"gradient", "analysis"},
          "gradient: MeshLab's finest-scale buffer; analysis: the mean curvature of the `curvature` input",
          true},
         {"analysis_scale",
          ParamType::Float,
          2.0,
          0.0,
          64.0,
          {},
          "the curvature input's analysis scale (ShapeAnalysis `scale`, pixels)",
          false}},
    };
    return info;
}

void RadianceScaling::setup(NodeSetup& setup) {
    const bool analysis = param<std::string>("curvature_source") == "analysis";
    const std::string curvature = setup.input("curvature");
    if (analysis && curvature.empty())
        throw Error(label() + ": curvature_source = analysis needs its `curvature` input connected (a ShapeAnalysis output)");
    if (!nearest_.handle()) nearest_ = Sampler(setup.context(), false, false, name() + "/nearest");
    std::unique_ptr<ComputePipeline>& pipeline = pipelines_[analysis ? 1 : 0];
    if (!pipeline)
        pipeline =
            std::make_unique<ComputePipeline>(setup.context(), setup.compiler(), "radiance_scaling.comp",
                                              ShaderDefines{{"LW_ANALYSIS_CURVATURE", analysis ? "1" : "0"}}, radianceLayouts());
    const std::string normal = setup.input("normal");
    const std::string depth = setup.input("depth");
    const std::string albedo = setup.input("albedo");
    const std::string result = setup.output("color");
    setup.graph().addPass(setup.scoped(), PassQueue::Compute, [&](PassBuilder& b) {
        b.cacheWhileUnchanged(parameterState());
        const ImageHandle normalImage = b.readImage(normal, ResourceUse::SampledRead);
        const ImageHandle depthImage = b.readImage(depth, ResourceUse::SampledRead);
        const ImageHandle albedoImage = b.readImage(albedo, ResourceUse::SampledRead);
        const ImageHandle curvatureImage = analysis ? b.readImage(curvature, ResourceUse::SampledRead) : ImageHandle{};
        const ImageHandle resultImage =
            b.createImage(result, {ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT}, ResourceUse::StorageWrite);
        return [this, analysis, normalImage, depthImage, albedoImage, curvatureImage, resultImage, program = pipeline.get(),
                nodeLabel = label()](PassContext& ctx) {
            for (const ImageHandle input : {normalImage, depthImage, albedoImage}) ctx.requireOutputExtent(input, nodeLabel);
            if (analysis) ctx.requireOutputExtent(curvatureImage, nodeLabel);
            const auto light = param<std::array<double, 3>>("light");
            const glm::vec3 direction{float(light[0]), float(light[1]), float(light[2])};
            if (!(glm::length(direction) > 0.0f)) throw Error(nodeLabel + ": parameter light must not be the zero vector");
            const VkSampler sampler = nearest_.handle();
            std::vector<DescriptorResource> resources{
                ctx.sampledImage("normal", normalImage, sampler), ctx.sampledImage("depth", depthImage, sampler),
                ctx.sampledImage("albedo", albedoImage, sampler), ctx.storageImage("result", resultImage)};
            if (analysis) resources.push_back(ctx.sampledImage("curvature", curvatureImage, sampler));
            const Image& target = ctx.image(resultImage);
            program->dispatch(ctx.cmd(), ctx.descriptors(), resources,
                              RadianceConstants{glm::vec4(glm::normalize(direction), float(param<double>("light_intensity"))),
                                                float(param<double>("enhancement")), float(param<double>("analysis_scale")),
                                                int32_t(displayNamed(param<std::string>("display"))),
                                                uint32_t(param<bool>("invert")), uint32_t(param<bool>("double_sided"))},
                              target.width(), target.height());
        };
    });
}

LW_REGISTER_NODE(RadianceScaling)

}  // namespace lw
