// A node written outside the engine and passes/: it registers itself, and the lightwarp
// program picks it up by linking this library (samples/CMakeLists.txt); no engine change.
// Use it from a graph file: samples/custom_node/desaturate.json.
#include "lightwarp/node.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/resources.hpp"

namespace example {

class Desaturate : public lw::Node {
public:
    static const lw::NodeTypeInfo& typeInfo() {
        static const lw::NodeTypeInfo info{
            "Desaturate",
            "Example third-party node: blends an 8-bit image toward its luminance",
            {{"color", lw::SlotKind::Image, "rgba8 display image"}},
            {{"color", lw::SlotKind::Image, "rgba8 display image, desaturated"}},
            {{"amount", lw::ParamType::Float, 1.0, 0.0, 1.0, {}, "0 keeps the colors, 1 is gray", false}}};
        return info;
    }

    void setup(lw::NodeSetup& setup) override {
        if (!pipeline_) {
            // The push constants are one float, `amount`: checked against the shader's Params.
            const lw::HostBlockLayouts host{lw::HostLayout{"float", sizeof(float), {{"amount", 0, sizeof(float)}}}};
            pipeline_ = std::make_unique<lw::ComputePipeline>(setup.context(), setup.compiler(),
                                                              LIGHTWARP_CUSTOM_NODE_DIR "/desaturate.comp", host);
            sampler_ = lw::Sampler(setup.context(), false, false, "desaturate");
        }
        const std::string input = setup.input("color"), output = setup.output("color");
        setup.graph().addPass(setup.scoped(), lw::PassQueue::Compute, [&](lw::PassBuilder& b) {
            const lw::ImageHandle source = b.readImage(input, lw::ResourceUse::SampledRead);
            const lw::ImageHandle target =
                b.createImage(output, {lw::ImageSize::relative(1.0f), VK_FORMAT_R8G8B8A8_UNORM}, lw::ResourceUse::StorageWrite);
            return [this, source, target](lw::PassContext& ctx) {
                const float amount = static_cast<float>(param<double>("amount"));
                pipeline_->dispatch(ctx.cmd(), ctx.descriptors(),
                                    {ctx.sampledImage("source", source, sampler_.handle()), ctx.storageImage("target", target)},
                                    amount, ctx.outputExtent().width, ctx.outputExtent().height);
            };
        });
    }

private:
    std::unique_ptr<lw::ComputePipeline> pipeline_;
    lw::Sampler sampler_;
};

LW_REGISTER_NODE(Desaturate)

}  // namespace example
