#include "shape_analysis.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "lightwarp/curvature_reference.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {

namespace {

// Formats of docs/shape_analysis.md ("Formats": why the intermediates stay fp32).
constexpr VkFormat kSurfaceFormat = VK_FORMAT_R32G32B32A32_SFLOAT;  // s.x, s.y, 0, coverage
constexpr VkFormat kDepthFormat = VK_FORMAT_R32_SFLOAT;
constexpr VkFormat kTensorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;  // xx, xy, yy, depth
constexpr VkFormat kCurvatureFormat = VK_FORMAT_R32G32B32A32_SFLOAT;

// Push-constant blocks of shaders/curvature_*.comp.
struct ThresholdConstants {
    float depthThreshold;
};
struct TensorConstants {
    float depthThreshold;
    float unitScale;
    uint32_t outputCurvature;
};
struct BlendConstants {
    float depthThreshold;
    float upperWeight;
    int32_t lowerLevel;
    int32_t upperLevel;
};

}  // namespace

const NodeTypeInfo& ShapeAnalysis::typeInfo() {
    static const NodeTypeInfo info{
        "ShapeAnalysis",
        "View-centered curvature tensor of the G-buffer at an analysis scale (edge-aware pyramid or diffusion)",
        {{"normal", SlotKind::Image, "G-buffer normal (RGBA16F: xyz view-space normal, w coverage)"},
         {"depth", SlotKind::Image, "G-buffer linear view depth (R32F, 0 = background)"}},
        {{"curvature", SlotKind::Image, "RGBA32F: kappa_u, kappa_v, u.x, u.y in 1/pixel; 0 on background"}},
        {{"scale", ParamType::Float, 2.0, 0.0, 64.0, {}, "analysis scale sigma in pixels", false},
         {"method", ParamType::Enum, "pyramid", {}, {}, {"pyramid", "diffusion"},
          "pyramid: cost flat in scale; diffusion: the paper's k passes", true},
         {"passes", ParamType::Int, 0, 0.0, 512.0, {}, "diffusion passes (0: round(2 scale^2))", true},
         {"depth_threshold", ParamType::Float, 0.03, 0.001, 1.0, {},
          "relative depth difference that breaks connectivity (occluding contours)", false}},
    };
    return info;
}

bool ShapeAnalysis::changesGraph(const ParamInfo& info) const {
    if (info.name == "scale") return param<std::string>("method") == "diffusion" && param<int>("passes") == 0;
    return info.changesGraph;
}

float ShapeAnalysis::depthThreshold() const { return float(param<double>("depth_threshold")); }

void ShapeAnalysis::checkInputs(const PassContext& ctx, const std::string& normal, const std::string& depth) const {
    for (const std::string& input : {normal, depth}) ctx.requireOutputExtent(input, label());
}

void ShapeAnalysis::createPipelines(NodeSetup& setup) {
    if (!nearest_.handle()) nearest_ = Sampler(setup.context(), false, false, name() + "/nearest");
    static constexpr const char* kShaders[KernelCount] = {"curvature_diffuse.comp", "curvature_tensor.comp",
                                                          "curvature_downsample.comp",
                                                          "curvature_upsample_blend.comp"};
    for (int kernel = 0; kernel < KernelCount; ++kernel)
        if (!pipelines_[kernel])
            pipelines_[kernel] = std::make_unique<ComputePipeline>(setup.context(), setup.compiler(), kShaders[kernel]);
}

void ShapeAnalysis::setup(NodeSetup& setup) {
    createPipelines(setup);
    if (param<std::string>("method") == "diffusion")
        setupDiffusion(setup);
    else
        setupPyramid(setup);
}

void ShapeAnalysis::setupDiffusion(NodeSetup& setup) {
    const int requested = param<int>("passes");
    const int passes = requested > 0 ? requested : reference::diffusionPassesForSigma(param<double>("scale"));
    const std::string normal = setup.input("normal");
    const std::string depth = setup.input("depth");
    std::string surface = normal;
    for (int step = 1; step <= passes; ++step) {
        const std::string smoothed = setup.scoped("smoothed" + std::to_string(step));
        setup.graph().addPass(
            setup.scoped("diffuse" + std::to_string(step)), PassQueue::Compute,
            [&](PassBuilder& b) {
                b.read(surface, ResourceUse::SampledRead);
                b.read(depth, ResourceUse::SampledRead);
                b.createImage(smoothed, {ImageSize::relative(1.0f), kSurfaceFormat}, ResourceUse::StorageWrite);
            },
            [this, normal, surface, depth, smoothed, step](PassContext& ctx) {
                const Image& target = ctx.image(smoothed);
                if (step == 1) checkInputs(ctx, normal, depth);
                pipelines_[Diffuse]->dispatch(ctx.cmd(), ctx.descriptors(),
                                              {ctx.sampledImage("sourceNormal", surface, nearest_.handle()),
                                               ctx.sampledImage("depth", depth, nearest_.handle()),
                                               ctx.storageImage("smoothedNormal", smoothed)},
                                              ThresholdConstants{depthThreshold()}, target.width(), target.height());
            });
        surface = smoothed;
    }
    const std::string curvature = setup.output("curvature");
    setup.graph().addPass(
        setup.scoped("tensor"), PassQueue::Compute,
        [&](PassBuilder& b) {
            b.read(surface, ResourceUse::SampledRead);
            b.read(depth, ResourceUse::SampledRead);
            b.createImage(curvature, {ImageSize::relative(1.0f), kCurvatureFormat}, ResourceUse::StorageWrite);
        },
        [this, normal, surface, depth, curvature](PassContext& ctx) {
            const Image& target = ctx.image(curvature);
            if (surface == normal) checkInputs(ctx, normal, depth);
            pipelines_[Tensor]->dispatch(ctx.cmd(), ctx.descriptors(),
                                         {ctx.sampledImage("surfaceNormal", surface, nearest_.handle()),
                                          ctx.sampledImage("surfaceDepth", depth, nearest_.handle()),
                                          ctx.storageImage("result", curvature)},
                                         TensorConstants{depthThreshold(), 1.0f, 1u}, target.width(), target.height());
        });
}

void ShapeAnalysis::setupPyramid(NodeSetup& setup) {
    const Extent extent = setup.graph().outputExtent();
    const int top = reference::topPyramidLevel(extent.width, extent.height);
    const std::string normal = setup.input("normal");
    const std::string depth = setup.input("depth");
    // Level l: ceil-halved sizes, exactly as reference::downsample.
    std::vector<std::string> tensors;
    std::string fineNormal = normal, fineDepth = depth;
    uint32_t width = extent.width, height = extent.height;
    for (int level = 1; level <= top; ++level) {
        width = (width + 1) / 2;
        height = (height + 1) / 2;
        const std::string suffix = std::to_string(level);
        const std::string coarseNormal = setup.scoped("normal" + suffix);
        const std::string coarseDepth = setup.scoped("depth" + suffix);
        const std::string tensor = setup.scoped("tensor" + suffix);
        const ImageSize size = ImageSize::absolute(width, height);
        setup.graph().addPass(
            setup.scoped("downsample" + suffix), PassQueue::Compute,
            [&](PassBuilder& b) {
                b.read(fineNormal, ResourceUse::SampledRead);
                b.read(fineDepth, ResourceUse::SampledRead);
                b.createImage(coarseNormal, {size, kSurfaceFormat}, ResourceUse::StorageWrite);
                b.createImage(coarseDepth, {size, kDepthFormat}, ResourceUse::StorageWrite);
            },
            [this, fineNormal, fineDepth, coarseNormal, coarseDepth, width, height](PassContext& ctx) {
                pipelines_[Downsample]->dispatch(ctx.cmd(), ctx.descriptors(),
                                                 {ctx.sampledImage("fineNormal", fineNormal, nearest_.handle()),
                                                  ctx.sampledImage("fineDepth", fineDepth, nearest_.handle()),
                                                  ctx.storageImage("coarseNormal", coarseNormal),
                                                  ctx.storageImage("coarseDepth", coarseDepth)},
                                                 ThresholdConstants{depthThreshold()}, width, height);
            });
        const float unitScale = std::ldexp(1.0f, -level);
        setup.graph().addPass(
            setup.scoped("tensor" + suffix), PassQueue::Compute,
            [&](PassBuilder& b) {
                b.read(coarseNormal, ResourceUse::SampledRead);
                b.read(coarseDepth, ResourceUse::SampledRead);
                b.createImage(tensor, {size, kTensorFormat}, ResourceUse::StorageWrite);
            },
            [this, coarseNormal, coarseDepth, tensor, unitScale, width, height](PassContext& ctx) {
                pipelines_[Tensor]->dispatch(ctx.cmd(), ctx.descriptors(),
                                             {ctx.sampledImage("surfaceNormal", coarseNormal, nearest_.handle()),
                                              ctx.sampledImage("surfaceDepth", coarseDepth, nearest_.handle()),
                                              ctx.storageImage("result", tensor)},
                                             TensorConstants{depthThreshold(), unitScale, 0u}, width, height);
            });
        tensors.push_back(tensor);
        fineNormal = coarseNormal;
        fineDepth = coarseDepth;
    }

    // Every level is read so that a scale change needs no recompile; the blend pushes the
    // two levels around the scale. A level the shader does not read (level 0, weight 0)
    // is bound to any image: the first level, or the G-buffer when there is none.
    const std::string curvature = setup.output("curvature");
    setup.graph().addPass(
        setup.scoped("blend"), PassQueue::Compute,
        [&](PassBuilder& b) {
            b.read(normal, ResourceUse::SampledRead);
            b.read(depth, ResourceUse::SampledRead);
            for (const std::string& tensor : tensors) b.read(tensor, ResourceUse::SampledRead);
            b.createImage(curvature, {ImageSize::relative(1.0f), kCurvatureFormat}, ResourceUse::StorageWrite);
        },
        [this, normal, depth, tensors, curvature, top](PassContext& ctx) {
            const Image& target = ctx.image(curvature);
            checkInputs(ctx, normal, depth);
            const reference::LevelBlend blend = reference::levelBlend(param<double>("scale"), top);
            const auto levelImage = [&](int level) {
                if (level >= 1) return tensors[size_t(level - 1)];
                return tensors.empty() ? normal : tensors[0];
            };
            pipelines_[UpsampleBlend]->dispatch(
                ctx.cmd(), ctx.descriptors(),
                {ctx.sampledImage("normal", normal, nearest_.handle()),
                 ctx.sampledImage("depth", depth, nearest_.handle()),
                 ctx.sampledImage("lowerTensor", levelImage(blend.lower), nearest_.handle()),
                 ctx.sampledImage("upperTensor", levelImage(blend.upper), nearest_.handle()),
                 ctx.storageImage("curvature", curvature)},
                BlendConstants{depthThreshold(), float(blend.upperWeight), blend.lower, blend.upper}, target.width(),
                target.height());
        });
}

LW_REGISTER_NODE(ShapeAnalysis)

}  // namespace lw
