#include "render_run.hpp"

#include <algorithm>

#include "lightwarp/error.hpp"
#include "lightwarp/frame_loop.hpp"
#include "lightwarp/readback.hpp"

namespace lw::cli {

RenderResult renderAndRead(RenderSetup& setup, uint32_t frames, const std::vector<std::string>& slots) {
    for (const std::string& slot : slots) {
        const auto& outputs = setup.nodes.outputs();
        if (std::none_of(outputs.begin(), outputs.end(), [&](const SlotRef& output) { return output.text() == slot; }))
            setup.nodes.addOutput(slot);
    }
    RenderGraph graph(*setup.context);
    setup.build(graph);
    FrameLoop loop(*setup.context);
    for (uint32_t frame = 0; frame < frames; ++frame) {
        setup.inputs.frameNumber = frame;
        loop.renderFrame(graph);
    }
    loop.finish();
    const Context& context = *setup.context;
    if (context.validationEnabled() && context.validationMessageCount() > 0)
        throw Error(std::to_string(context.validationMessageCount()) +
                    " validation messages; first: " + context.validationMessages().front());

    RenderResult result;
    for (const std::string& slot : slots)
        if (!result.images.count(slot))
            result.images.emplace(slot, readImageRGBA32F(context, graph.image(slot), graph.finalLayout(slot)));
    result.capture = loop.profiler().capture();
    result.capture.width = setup.width;
    result.capture.height = setup.height;
    result.capture.cpuCompileMs = graph.statistics().compileCpuMs;
    return result;
}

}  // namespace lw::cli
