#include "render_run.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "fault_injection.hpp"
#include "interrupt.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/readback.hpp"

namespace lw::cli {

void GraphRunner::prepare(const std::vector<std::string>& slots) {
    for (const std::string& slot : slots) {
        const auto& outputs = setup_.nodes.outputs();
        if (std::none_of(outputs.begin(), outputs.end(), [&](const SlotRef& output) { return output.text() == slot; })) {
            setup_.nodes.addOutput(slot);
            graph_.reset();
        }
    }
    if (!graph_) {
        auto graph = std::make_unique<RenderGraph>(*setup_.context);
        try {
            setup_.build(*graph);
            graph->compile();
        } catch (const Error& error) {
            throw Error("the graph at " + std::to_string(setup_.width) + "x" + std::to_string(setup_.height) + ": " +
                        error.what());
        }
        graph_ = std::move(graph);
        ++graphBuilds_;
    }
}

RenderResult GraphRunner::render(uint32_t frames, const std::vector<std::string>& slots,
                                 const std::function<bool()>& stopRequested, uint64_t firstFrame) {
    prepare(slots);
    RenderGraph& graph = *graph_;
    RenderResult result;
    FrameLoop loop(*setup_.context);
    injectResultFromEnvironment();  // test-only; counts from the first frame
    // Long renders tell how far they are, once a second, on stderr.
    auto nextProgress = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    for (uint32_t frame = 0; frame < frames && !stopRequested(); ++frame) {
        setup_.inputs.frameNumber = firstFrame + frame;
        loop.renderFrame(graph);
        if (std::chrono::steady_clock::now() >= nextProgress) {
            std::fprintf(stderr, "lightwarp: rendered %u of %u frames\n", frame + 1, frames);
            nextProgress = std::chrono::steady_clock::now() + std::chrono::seconds(1);
        }
    }
    loop.finish();
    const Context& context = *setup_.context;
    if (context.validationEnabled() && context.validationMessageCount() > 0)
        throw Error(std::to_string(context.validationMessageCount()) +
                    " validation messages; first: " + context.validationMessages().front());

    result.interrupted = loop.framesSubmitted() < frames;
    for (const std::string& slot : slots)
        if (!result.interrupted && !result.images.count(slot))
            result.images.emplace(slot, readImageRGBA32F(context, graph.image(slot), graph.finalLayout(slot)));
    result.capture = loop.profiler().capture();
    result.capture.width = setup_.width;
    result.capture.height = setup_.height;
    result.capture.cpuCompileMs = graph.statistics().compileCpuMs;
    result.capture.graphAllocatedBytes = graph.statistics().allocatedBytes;
    result.capture.graphTransientBytes = graph.statistics().transientBytes;
    result.capture.cachedPasses = graph.skippedPasses();
    return result;
}

RenderResult renderAndRead(RenderSetup& setup, uint32_t frames, const std::vector<std::string>& slots) {
    GraphRunner runner(setup);
    runner.prepare(slots);
    stopAtFrameBoundaries();  // a signal before this ends the process at once: nothing to keep yet
    return runner.render(frames, slots, interruptRequested);
}

}  // namespace lw::cli
