#include "tone_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "lightwarp/render_graph.hpp"
#include "lightwarp/tone_map_math.hpp"

namespace lw {
namespace {

// std430 twin of the push-constant block of shaders/tone_map.comp.
struct ToneMapConstants {
    float exposureScale;
    int32_t toneOperator;
};

}  // namespace

const NodeTypeInfo& ToneMap::typeInfo() {
    static const NodeTypeInfo info{
        "ToneMap",
        "Linear HDR radiance to display-ready sRGB-encoded 8-bit color",
        {{"color", SlotKind::Image, "linear HDR radiance (any float color format), at the output extent"}},
        {{"color", SlotKind::Image,
          "R8G8B8A8_UNORM holding sRGB-encoded display bytes (write them as they are; alpha copied, clamped)"}},
        {{"exposure", ParamType::Float, 0.0, -20.0, 20.0, {}, "exposure in EV stops: radiance is scaled by 2^exposure"},
         {"operator", ParamType::Enum, "aces", std::nullopt, std::nullopt,
          {kToneOperatorNames.begin(), kToneOperatorNames.end()},
          "tone curve: aces (Narkowicz's ACES fit), reinhard (x / (1 + x)) or clamp"}},
    };
    return info;
}

void ToneMap::setup(NodeSetup& setup) {
    // Made once: a rebuilt graph may be declared while frames that use them are in flight.
    if (!pipeline_) {
        pipeline_ = std::make_unique<ComputePipeline>(setup.context(), setup.compiler(), "tone_map.comp");
        sampler_ = std::make_unique<Sampler>(setup.context(), /*linear=*/false, /*repeatU=*/false, setup.scoped("sampler"));
    }
    const std::string input = setup.input("color");
    const std::string output = setup.output("color");
    setup.graph().addPass(
        setup.scoped(), PassQueue::Compute,
        [&](PassBuilder& builder) {
            builder.read(input, ResourceUse::SampledRead);
            builder.createImage(output, {ImageSize::relative(1.0f), VK_FORMAT_R8G8B8A8_UNORM}, ResourceUse::StorageWrite);
        },
        // Parameters are read while recording, so a change shows on the next frame.
        [this, input, output, nodeLabel = label()](PassContext& ctx) {
            ctx.requireOutputExtent(input, nodeLabel);
            const auto op = std::find(kToneOperatorNames.begin(), kToneOperatorNames.end(), param<std::string>("operator"));
            const ToneMapConstants constants{static_cast<float>(std::exp2(param<double>("exposure"))),
                                             static_cast<int32_t>(op - kToneOperatorNames.begin())};
            pipeline_->dispatch(ctx.cmd(), ctx.descriptors(),
                                {ctx.sampledImage("radiance", input, sampler_->handle()), ctx.storageImage("display", output)},
                                constants, ctx.outputExtent().width, ctx.outputExtent().height);
        });
}

LW_REGISTER_NODE(ToneMap)

}  // namespace lw
