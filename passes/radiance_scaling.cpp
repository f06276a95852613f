#include "radiance_scaling.hpp"

#include <array>
#include <string>

#include <glm/geometric.hpp>
#include <glm/vec4.hpp>

#include "lightwarp/enhancement_target.hpp"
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
    float transition;
    uint32_t sphereCount;
    uint32_t anisotropic;
    glm::vec2 direction;
};
HostBlockLayouts radianceLayouts() {
    return {LW_HOST_LAYOUT(RadianceConstants, light, enhancement, analysisScale, display, invert, doubleSided, transition,
                           sphereCount, anisotropic, direction),
            {}};
}

// lw::ExposureRecord (passes/tone_map.hpp, which another pass may not include): the shader
// reads its first member, the EV.
constexpr VkDeviceSize kExposureRecordBytes = 16;

RadianceDisplay displayNamed(const std::string& name) {
    if (name == "descriptor_color") return RadianceDisplay::ColorDescriptor;
    if (name == "descriptor_grey") return RadianceDisplay::GreyDescriptor;
    if (name == "radiance") return RadianceDisplay::Radiance;
    if (name == "lit_sphere") return RadianceDisplay::LitSphere;
    return RadianceDisplay::Lambert;
}

// The shader variant's index in RadianceScaling::pipelines_.
size_t variantIndex(bool analysis, bool colorInput, bool exposureInput, bool sphereImages) {
    return (analysis ? 1 : 0) + (colorInput ? 2 : 0) + (exposureInput ? 4 : 0) + (sphereImages ? 8 : 0);
}

}  // namespace

const NodeTypeInfo& RadianceScaling::typeInfo() {
    static const NodeTypeInfo info{
        "RadianceScaling",
        "Radiance scaling as MeshLab computes it: Lambert shading, a lit image or lit spheres scaled by a function of "
        "curvature and the shading value",
        {{"normal", SlotKind::Image, "G-buffer normal (view space, w coverage)"},
         {"depth", SlotKind::Image, "G-buffer linear depth"},
         {"albedo", SlotKind::Image, "G-buffer linear base colour (rgb)"},
         {"curvature", SlotKind::Image, "ShapeAnalysis output (kappa_u, kappa_v, u.x, u.y), for curvature_source = analysis",
          /*optional=*/true},
         {"color", SlotKind::Image, "linear radiance (a Shade node's `color`, alpha coverage), for display = radiance",
          /*optional=*/true},
         {"exposure", SlotKind::Buffer,
          "a ToneMap's `exposure` output: display = radiance takes s at its exposure (2^EV x luminance)",
          /*optional=*/true}},
        {{"color", SlotKind::Image, "RGBA32F linear colour, alpha coverage"}},
        {{"enhancement", ParamType::Float, 0.5, 0.0, 1.0, {}, "strength e: c = tanh(c0 * 15 e / 3.11622)", false},
         {"invert", ParamType::Bool, false, {}, {}, {}, "flip the curvature's sign (concave brightened)", false},
         {"display",
          ParamType::Enum,
          "lambert",
          {},
          {},
          {"lambert", "descriptor_color", "descriptor_grey", "radiance", "lit_sphere"},
          "scaled Lambert shading, the curvature as colours (convex blue, concave red) or grey, the scaled `color` "
          "input, or the procedural lit spheres scaled",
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
          false},
         {"transition",
          ParamType::Float,
          0.5,
          0.0,
          1.0,
          {},
          "lit-sphere pair: the strength e of the curvature that mixes the concave sphere into the convex one",
          false},
         {"lit_spheres",
          ParamType::Enum,
          "pair",
          {},
          {},
          {"pair", "convex"},
          "lit_sphere display: the convex and concave spheres mixed by curvature, or the convex sphere alone",
          false},
         {"curvature_form",
          ParamType::Enum,
          "mean",
          {},
          {},
          {"mean", "anisotropic"},
          "curvature_source = analysis: the mean curvature, or the curvature along the light's screen direction "
          "(the principal curvatures; the mean for a light along the view axis)",
          false},
         {"convex_sphere",
          ParamType::Path,
          "",
          {},
          {},
          {},
          "lit_sphere display: a square image file (PNG, EXR, ...) of the convex sphere, read at n.xy / 2 + 1/2 "
          "(linear after decoding); empty: the procedural clay sphere",
          true},
         {"concave_sphere",
          ParamType::Path,
          "",
          {},
          {},
          {},
          "lit_sphere display: the same for the concave sphere of the pair; empty: the procedural one",
          true},
         targetContrastParam()},
    };
    return info;
}

void RadianceScaling::setup(NodeSetup& setup) {
    const bool analysis = param<std::string>("curvature_source") == "analysis";
    const std::string curvature = setup.input("curvature");
    if (analysis && curvature.empty())
        throw Error(label() + ": curvature_source = analysis needs its `curvature` input connected (a ShapeAnalysis output)");
    const std::string color = setup.input("color");
    const std::string exposure = setup.input("exposure");
    const bool colorInput = !color.empty(), exposureInput = !exposure.empty();
    const bool sphereImages = !param<std::string>("convex_sphere").empty() || !param<std::string>("concave_sphere").empty();
    if (!nearest_.handle()) nearest_ = Sampler(setup.context(), false, false, name() + "/nearest");
    std::unique_ptr<ComputePipeline>& pipeline = pipelines_[variantIndex(analysis, colorInput, exposureInput, sphereImages)];
    if (!pipeline)
        pipeline = std::make_unique<ComputePipeline>(setup.context(), setup.compiler(), "radiance_scaling.comp",
                                                     ShaderDefines{{"LW_ANALYSIS_CURVATURE", analysis ? "1" : "0"},
                                                                   {"LW_COLOR_INPUT", colorInput ? "1" : "0"},
                                                                   {"LW_EXPOSURE_INPUT", exposureInput ? "1" : "0"},
                                                                   {"LW_SPHERE_IMAGES", sphereImages ? "1" : "0"}},
                                                     radianceLayouts());
    std::string convexSphere, concaveSphere;
    VkSampler sphereSampler = VK_NULL_HANDLE;
    if (sphereImages) {
        sphereSampler = spheres_.sampler(setup.context()).handle();
        const ExternalState sampled{VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                                    VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        convexSphere = setup.scoped("convex_sphere");
        concaveSphere = setup.scoped("concave_sphere");
        for (const auto& [slot, convex] : {std::pair{convexSphere, true}, std::pair{concaveSphere, false}}) {
            const std::string param = convex ? "convex_sphere" : "concave_sphere";
            setup.graph().importImage(
                slot, spheres_.picture(setup.context(), this->param<std::string>(param), convex, label() + ": " + param), sampled,
                sampled);
        }
    }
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
        const ImageHandle colorImage = colorInput ? b.readImage(color, ResourceUse::SampledRead) : ImageHandle{};
        const BufferHandle exposureBuffer = exposureInput ? b.readBuffer(exposure, ResourceUse::StorageRead) : BufferHandle{};
        const ImageHandle convexImage = sphereImages ? b.readImage(convexSphere, ResourceUse::SampledRead) : ImageHandle{};
        const ImageHandle concaveImage = sphereImages ? b.readImage(concaveSphere, ResourceUse::SampledRead) : ImageHandle{};
        const ImageHandle resultImage =
            b.createImage(result, {ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT}, ResourceUse::StorageWrite);
        return [this, analysis, colorInput, exposureInput, sphereImages, normalImage, depthImage, albedoImage, curvatureImage,
                colorImage, exposureBuffer, convexImage, concaveImage, sphereSampler, resultImage, exposure,
                program = pipeline.get(), nodeLabel = label()](PassContext& ctx) {
            for (const ImageHandle input : {normalImage, depthImage, albedoImage}) ctx.requireOutputExtent(input, nodeLabel);
            if (analysis) ctx.requireOutputExtent(curvatureImage, nodeLabel);
            if (colorInput) ctx.requireOutputExtent(colorImage, nodeLabel);
            if (exposureInput && ctx.buffer(exposureBuffer).size() < kExposureRecordBytes)
                throw Error(nodeLabel + ": exposure input '" + exposure + "' holds " +
                            std::to_string(ctx.buffer(exposureBuffer).size()) + " bytes, not an exposure record (" +
                            std::to_string(kExposureRecordBytes) + ")");
            const RadianceDisplay display = displayNamed(param<std::string>("display"));
            if (display == RadianceDisplay::Radiance && !colorInput)
                throw Error(nodeLabel +
                            ": display = radiance needs its `color` input connected (linear radiance, e.g. a "
                            "Shade node's `color`)");
            const auto light = param<std::array<double, 3>>("light");
            const glm::vec3 direction{float(light[0]), float(light[1]), float(light[2])};
            if (!(glm::length(direction) > 0.0f)) throw Error(nodeLabel + ": parameter light must not be the zero vector");
            const bool anisotropic = param<std::string>("curvature_form") == "anisotropic";
            if (anisotropic && !analysis)
                throw Error(nodeLabel +
                            ": curvature_form = anisotropic needs curvature_source = analysis (the principal "
                            "curvatures of a ShapeAnalysis `curvature`)");
            // A light along the view axis has no screen direction: the mean form then.
            const glm::vec2 screen(glm::normalize(direction));
            const bool directional = anisotropic && glm::length(screen) > 1e-6f;
            const VkSampler sampler = nearest_.handle();
            std::vector<DescriptorResource> resources{
                ctx.sampledImage("normal", normalImage, sampler), ctx.sampledImage("depth", depthImage, sampler),
                ctx.sampledImage("albedo", albedoImage, sampler), ctx.storageImage("result", resultImage)};
            if (analysis) resources.push_back(ctx.sampledImage("curvature", curvatureImage, sampler));
            if (colorInput) resources.push_back(ctx.sampledImage("color", colorImage, sampler));
            if (exposureInput) resources.push_back(ctx.storageBuffer("exposure", exposureBuffer));
            if (sphereImages) {
                resources.push_back(ctx.sampledImage("convexSphere", convexImage, sphereSampler));
                resources.push_back(ctx.sampledImage("concaveSphere", concaveImage, sphereSampler));
            }
            const Image& target = ctx.image(resultImage);
            program->dispatch(
                ctx.cmd(), ctx.descriptors(), resources,
                RadianceConstants{glm::vec4(glm::normalize(direction), float(param<double>("light_intensity"))),
                                  float(param<double>("enhancement")), float(param<double>("analysis_scale")), int32_t(display),
                                  uint32_t(param<bool>("invert")), uint32_t(param<bool>("double_sided")),
                                  float(param<double>("transition")), param<std::string>("lit_spheres") == "pair" ? 2u : 1u,
                                  directional ? 1u : 0u, directional ? glm::normalize(screen) : glm::vec2(0.0f)},
                target.width(), target.height());
        };
    });
}

LW_REGISTER_NODE(RadianceScaling)

}  // namespace lw
