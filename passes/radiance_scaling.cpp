#include "radiance_scaling.hpp"

#include <array>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/packing.hpp>
#include <glm/vec4.hpp>

#include "lightwarp/error.hpp"
#include "lightwarp/image_io.hpp"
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
};
HostBlockLayouts radianceLayouts() {
    return {LW_HOST_LAYOUT(RadianceConstants, light, enhancement, analysisScale, display, invert, doubleSided, transition,
                           sphereCount),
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

// The procedural spheres as an image where only the other sphere comes from a file.
constexpr uint32_t kProceduralSphereSize = 256;
// A lit sphere is a picture of one sphere: beyond 8K a file is more likely a mistake.
constexpr uint32_t kMaxSphereSize = 8192;

// Linear RGB of a lit sphere, row 0 at the top (uv.y = 1), as RGBA16F texels.
std::vector<uint16_t> sphereTexels(const ImageRGBA32F& image) {
    std::vector<uint16_t> halves(image.texels.size());
    for (size_t i = 0; i < halves.size(); ++i) halves[i] = glm::packHalf1x16(i % 4 == 3 ? 1.0f : image.texels[i]);
    return halves;
}

ImageRGBA32F proceduralSphere(bool convex) {
    ImageRGBA32F image{kProceduralSphereSize, kProceduralSphereSize, {}, 0};
    image.texels.resize(size_t(kProceduralSphereSize) * kProceduralSphereSize * 4);
    for (uint32_t y = 0; y < kProceduralSphereSize; ++y)
        for (uint32_t x = 0; x < kProceduralSphereSize; ++x) {
            const glm::vec2 uv((x + 0.5f) / kProceduralSphereSize, 1.0f - (y + 0.5f) / kProceduralSphereSize);
            const glm::vec3 rgb = convex ? radianceConvexSphere(uv) : radianceConcaveSphere(uv);
            float* texel = &image.texels[(size_t(y) * kProceduralSphereSize + x) * 4];
            texel[0] = rgb.r, texel[1] = rgb.g, texel[2] = rgb.b, texel[3] = 1.0f;
        }
    return image;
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
          true}},
    };
    return info;
}

const Image& RadianceScaling::sphereImage(const Context& context, const std::string& param, bool convex) {
    const std::string path = this->param<std::string>(param);
    const std::string key = path.empty() ? std::string(convex ? "procedural convex" : "procedural concave") : "file " + path;
    auto found = sphereImages_.find(key);
    if (found != sphereImages_.end()) return found->second;
    ImageRGBA32F pixels;
    if (path.empty()) {
        pixels = proceduralSphere(convex);
    } else {
        const std::string what = label() + ": " + param + " '" + path + "'";
        try {
            pixels = loadImageRGBA32F(path,
                                      ImageLoadLimits{kMaxSphereSize, kMaxSphereSize, uint64_t{kMaxSphereSize} * kMaxSphereSize});
        } catch (const Error& error) {
            throw Error(label() + ": " + param + ": " + error.what());
        }
        if (pixels.width != pixels.height)
            throw Error(what + " is " + std::to_string(pixels.width) + "x" + std::to_string(pixels.height) +
                        ", not square: a lit sphere is a picture of a sphere that fills it");
        for (size_t i = 0; i < pixels.texels.size(); ++i)
            if (i % 4 != 3 && !std::isfinite(pixels.texels[i]))
                throw Error(what + " holds a non-finite value at texel " + std::to_string(i / 4));
    }
    Image image(context,
                ImageDesc{pixels.width, pixels.height, VK_FORMAT_R16G16B16A16_SFLOAT,
                          VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, 1},
                name() + "/" + param);
    uploadImage(context, image, asBytes(sphereTexels(pixels)), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    return sphereImages_.emplace(key, std::move(image)).first->second;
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
    if (sphereImages) {
        if (!sphereSampler_.handle())
            sphereSampler_ = Sampler(setup.context(), true, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                                     VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, name() + "/sphere");
        const ExternalState sampled{VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                                    VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        convexSphere = setup.scoped("convex_sphere");
        concaveSphere = setup.scoped("concave_sphere");
        setup.graph().importImage(convexSphere, sphereImage(setup.context(), "convex_sphere", true), sampled, sampled);
        setup.graph().importImage(concaveSphere, sphereImage(setup.context(), "concave_sphere", false), sampled, sampled);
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
                colorImage, exposureBuffer, convexImage, concaveImage, resultImage, exposure, program = pipeline.get(),
                nodeLabel = label()](PassContext& ctx) {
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
            const VkSampler sampler = nearest_.handle();
            std::vector<DescriptorResource> resources{
                ctx.sampledImage("normal", normalImage, sampler), ctx.sampledImage("depth", depthImage, sampler),
                ctx.sampledImage("albedo", albedoImage, sampler), ctx.storageImage("result", resultImage)};
            if (analysis) resources.push_back(ctx.sampledImage("curvature", curvatureImage, sampler));
            if (colorInput) resources.push_back(ctx.sampledImage("color", colorImage, sampler));
            if (exposureInput) resources.push_back(ctx.storageBuffer("exposure", exposureBuffer));
            if (sphereImages) {
                resources.push_back(ctx.sampledImage("convexSphere", convexImage, sphereSampler_.handle()));
                resources.push_back(ctx.sampledImage("concaveSphere", concaveImage, sphereSampler_.handle()));
            }
            const Image& target = ctx.image(resultImage);
            program->dispatch(
                ctx.cmd(), ctx.descriptors(), resources,
                RadianceConstants{glm::vec4(glm::normalize(direction), float(param<double>("light_intensity"))),
                                  float(param<double>("enhancement")), float(param<double>("analysis_scale")), int32_t(display),
                                  uint32_t(param<bool>("invert")), uint32_t(param<bool>("double_sided")),
                                  float(param<double>("transition")), param<std::string>("lit_spheres") == "pair" ? 2u : 1u},
                target.width(), target.height());
        };
    });
}

LW_REGISTER_NODE(RadianceScaling)

}  // namespace lw
