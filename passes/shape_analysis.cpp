#include "shape_analysis.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "lightwarp/curvature_scale.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {

namespace {

// Formats of docs/shape_analysis.md ("Formats": why the intermediates stay fp32).
constexpr VkFormat kTensorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;  // xx, xy, yy, signed depth
// The node's output: rgba16f (8 bytes per pixel less than the tensors' fp32), whose rounding of
// at most one ulp (2^-10 relative) per value stays far below what the warp resolves
// (docs/shape_analysis.md).
constexpr VkFormat kCurvatureFormat = VK_FORMAT_R16G16B16A16_SFLOAT;

// Push-constant blocks of shaders/curvature_*.comp.
struct ThresholdConstants {
    float depthThreshold;
};
struct BlendConstants {
    float depthThreshold;
    float upperWeight;
    int32_t lowerLevel;
    int32_t upperLevel;
};
HostLayout thresholdConstantsLayout() { return LW_HOST_LAYOUT(ThresholdConstants, depthThreshold); }
HostLayout blendConstantsLayout() { return LW_HOST_LAYOUT(BlendConstants, depthThreshold, upperWeight, lowerLevel, upperLevel); }

}  // namespace

const NodeTypeInfo& ShapeAnalysis::typeInfo() {
    static const NodeTypeInfo info{
        "ShapeAnalysis",
        "View-centered curvature tensor of the G-buffer at an analysis scale (edge-aware pyramid or diffusion)",
        {{"normal", SlotKind::Image, "G-buffer normal (RGBA16F: xyz view-space normal, w coverage)"},
         {"depth", SlotKind::Image, "G-buffer linear view depth (R32F, 0 = background)"}},
        {{"curvature", SlotKind::Image, "RGBA32F: kappa_u, kappa_v, u.x, u.y in 1/pixel; 0 on background"}},
        {{"scale", ParamType::Float, 2.0, 0.0, 64.0, {}, "analysis scale sigma in pixels", false},
         {"method",
          ParamType::Enum,
          "pyramid",
          {},
          {},
          {"pyramid", "diffusion"},
          "pyramid: cost flat in scale; diffusion: the paper's k passes",
          true},
         {"passes", ParamType::Int, 0, 0.0, 512.0, {}, "diffusion passes (0: round(2 scale^2))", true},
         {"depth_threshold",
          ParamType::Float,
          0.03,
          0.001,
          1.0,
          {},
          "relative depth difference that breaks connectivity (occluding contours)",
          false}},
    };
    return info;
}

bool ShapeAnalysis::changesGraph(const ParamInfo& info) const {
    if (info.name == "scale") return param<std::string>("method") == "diffusion" && param<int>("passes") == 0;
    return info.changesGraph;
}

std::optional<TileFootprint> ShapeAnalysis::tileFootprint(uint32_t width, uint32_t height) const {
    if (param<std::string>("method") == "diffusion") return TileFootprint{uint32_t(diffusionReach(diffusionPasses()))};
    // The same blend in a tile needs its top level at least `upper`: a side of 2^(upper + 1).
    // Where the image's blend is clamped to its top level, that is the image's top level too.
    const LevelBlend blend = levelBlend(param<double>("scale"), topPyramidLevel(width, height));
    const uint32_t cell = 1u << blend.upper;
    return TileFootprint{uint32_t(pyramidReach(blend.upper)), cell, 2 * cell};
}

int ShapeAnalysis::diffusionPasses() const {
    const int requested = param<int>("passes");
    return requested > 0 ? requested : diffusionPassesForSigma(param<double>("scale"));
}

float ShapeAnalysis::depthThreshold() const { return float(param<double>("depth_threshold")); }

void ShapeAnalysis::checkInputs(const PassContext& ctx, ImageHandle normal, ImageHandle depth) const {
    for (const ImageHandle input : {normal, depth}) ctx.requireOutputExtent(input, label());
}

void ShapeAnalysis::createPipelines(NodeSetup& setup) {
    if (!nearest_.handle()) nearest_ = Sampler(setup.context(), false, false, name() + "/nearest");
    // The tensor and diffusion kernels write a tensor, or with LW_CURVATURE_RESULT the curvature
    // (its format: kCurvatureFormat).
    static constexpr const char* kShaders[KernelCount] = {"curvature_diffuse.comp",    "curvature_diffuse.comp",
                                                          "curvature_tensor.comp",     "curvature_tensor.comp",
                                                          "curvature_downsample.comp", "curvature_upsample_blend.comp"};
    const ShaderDefines curvatureResult{{"LW_CURVATURE_RESULT", "1"}};
    for (int kernel = 0; kernel < KernelCount; ++kernel)
        if (!pipelines_[kernel])
            pipelines_[kernel] = std::make_unique<ComputePipeline>(
                setup.context(), setup.compiler(), kShaders[kernel],
                kernel == DiffuseToCurvature || kernel == TensorToCurvature ? curvatureResult : ShaderDefines{},
                HostBlockLayouts{kernel == UpsampleBlend ? blendConstantsLayout() : thresholdConstantsLayout()});
}

void ShapeAnalysis::setup(NodeSetup& setup) {
    createPipelines(setup);
    if (param<std::string>("method") == "diffusion")
        setupDiffusion(setup);
    else
        setupPyramid(setup);
}

std::string ShapeAnalysis::addTensorPass(NodeSetup& setup, const std::string& result, bool outputCurvature) {
    const std::string normal = setup.input("normal");
    const std::string depth = setup.input("depth");
    setup.graph().addPass(setup.scoped("tensor"), PassQueue::Compute, [&](PassBuilder& b) {
        b.cacheWhileUnchanged(parameterState());
        const ImageHandle normalImage = b.readImage(normal, ResourceUse::SampledRead);
        const ImageHandle depthImage = b.readImage(depth, ResourceUse::SampledRead);
        // The node's own intermediates are remade rather than kept by a caching graph: its passes
        // change together (one parameter state), so only the curvature need outlive the frame.
        const ImageHandle resultImage =
            b.createImage(result,
                          {ImageSize::relative(1.0f), outputCurvature ? kCurvatureFormat : kTensorFormat, 1, false,
                           /*recomputed=*/!outputCurvature},
                          ResourceUse::StorageWrite);
        return [this, normalImage, depthImage, resultImage, outputCurvature](PassContext& ctx) {
            const Image& target = ctx.image(resultImage);
            checkInputs(ctx, normalImage, depthImage);
            pipelines_[outputCurvature ? TensorToCurvature : Tensor]->dispatch(
                ctx.cmd(), ctx.descriptors(),
                {ctx.sampledImage("normal", normalImage, nearest_.handle()),
                 ctx.sampledImage("depth", depthImage, nearest_.handle()), ctx.storageImage("result", resultImage)},
                ThresholdConstants{depthThreshold()}, target.width(), target.height());
        };
    });
    return result;
}

void ShapeAnalysis::setupDiffusion(NodeSetup& setup) {
    const int passes = diffusionPasses();
    const std::string curvature = setup.output("curvature");
    // The tensor once, then k passes on it; the last one writes the curvature.
    std::string tensor = addTensorPass(setup, passes == 0 ? curvature : setup.scoped("tensor"), passes == 0);
    for (int step = 1; step <= passes; ++step) {
        const bool last = step == passes;
        const std::string smoothed = last ? curvature : setup.scoped("smoothed" + std::to_string(step));
        setup.graph().addPass(setup.scoped("diffuse" + std::to_string(step)), PassQueue::Compute, [&](PassBuilder& b) {
            b.cacheWhileUnchanged(parameterState());
            const ImageHandle source = b.readImage(tensor, ResourceUse::SampledRead);
            const ImageHandle result = b.createImage(
                smoothed, {ImageSize::relative(1.0f), last ? kCurvatureFormat : kTensorFormat, 1, false, /*recomputed=*/!last},
                ResourceUse::StorageWrite);
            return [this, source, result, last](PassContext& ctx) {
                const Image& target = ctx.image(result);
                pipelines_[last ? DiffuseToCurvature : Diffuse]->dispatch(
                    ctx.cmd(), ctx.descriptors(),
                    {ctx.sampledImage("sourceTensor", source, nearest_.handle()), ctx.storageImage("result", result)},
                    ThresholdConstants{depthThreshold()}, target.width(), target.height());
            };
        });
        tensor = smoothed;
    }
}

void ShapeAnalysis::setupPyramid(NodeSetup& setup) {
    const Extent extent = setup.graph().outputExtent();
    const int top = topPyramidLevel(extent.width, extent.height);
    const std::string base = addTensorPass(setup, setup.scoped("tensor"), false);
    // Level l: half of level l - 1, rounded up, exactly as reference::downsample. Relative
    // sizes follow a resize; the number of levels was chosen for this extent (checked below).
    std::vector<std::string> levels;
    std::string fine = base;
    for (int level = 1; level <= top; ++level) {
        const std::string suffix = std::to_string(level);
        const std::string coarse = setup.scoped("tensor" + suffix);
        const ImageSize size = ImageSize::relativeTo(fine, 0.5f);
        setup.graph().addPass(setup.scoped("downsample" + suffix), PassQueue::Compute, [&](PassBuilder& b) {
            b.cacheWhileUnchanged(parameterState());
            const ImageHandle fineImage = b.readImage(fine, ResourceUse::SampledRead);
            const ImageHandle coarseImage =
                b.createImage(coarse, {size, kTensorFormat, 1, false, /*recomputed=*/true}, ResourceUse::StorageWrite);
            return [this, fineImage, coarseImage](PassContext& ctx) {
                const Image& target = ctx.image(coarseImage);
                pipelines_[Downsample]->dispatch(
                    ctx.cmd(), ctx.descriptors(),
                    {ctx.sampledImage("fineTensor", fineImage, nearest_.handle()), ctx.storageImage("coarseTensor", coarseImage)},
                    ThresholdConstants{depthThreshold()}, target.width(), target.height());
            };
        });
        levels.push_back(coarse);
        fine = coarse;
    }

    // Every level is read so that a scale change needs no recompile; the blend
    // pushes the two levels around the scale. A level the shader does not read
    // (level 0, weight 0) is bound to any image: the first level, or the base
    // tensor when there is none.
    const std::string curvature = setup.output("curvature");
    setup.graph().addPass(setup.scoped("blend"), PassQueue::Compute, [&](PassBuilder& b) {
        b.cacheWhileUnchanged(parameterState());
        const ImageHandle baseImage = b.readImage(base, ResourceUse::SampledRead);
        std::vector<ImageHandle> levelImages;
        for (const std::string& level : levels) levelImages.push_back(b.readImage(level, ResourceUse::SampledRead));
        const ImageHandle curvatureImage =
            b.createImage(curvature, {ImageSize::relative(1.0f), kCurvatureFormat}, ResourceUse::StorageWrite);
        return [this, baseImage, levelImages, curvatureImage, top](PassContext& ctx) {
            const Extent now = ctx.outputExtent();
            if (topPyramidLevel(now.width, now.height) != top)
                throw Error(label() + ": the pyramid has " + std::to_string(top) + " levels, but a " + std::to_string(now.width) +
                            "x" + std::to_string(now.height) + " output needs " +
                            std::to_string(topPyramidLevel(now.width, now.height)) + ": rebuild the graph after this resize");
            const Image& target = ctx.image(curvatureImage);
            const LevelBlend blend = levelBlend(param<double>("scale"), top);
            const auto levelImage = [&](int level) {
                if (level >= 1) return levelImages[size_t(level - 1)];
                return levelImages.empty() ? baseImage : levelImages[0];
            };
            pipelines_[UpsampleBlend]->dispatch(
                ctx.cmd(), ctx.descriptors(),
                {ctx.sampledImage("baseTensor", baseImage, nearest_.handle()),
                 ctx.sampledImage("lowerTensor", levelImage(blend.lower), nearest_.handle()),
                 ctx.sampledImage("upperTensor", levelImage(blend.upper), nearest_.handle()),
                 ctx.storageImage("curvature", curvatureImage)},
                BlendConstants{depthThreshold(), float(blend.upperWeight), blend.lower, blend.upper}, target.width(),
                target.height());
        };
    });
}

LW_REGISTER_NODE(ShapeAnalysis)

}  // namespace lw
