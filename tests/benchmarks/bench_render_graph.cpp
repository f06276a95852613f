// Render graph CPU costs: compile() (plan + creating and placing the transients) for
// chains of 10, 100 and 1000 passes, the pure compileGraph() alone on the same
// declarations, and the per-frame record + submit overhead of a 10-pass graph (GPU time
// excluded).
#include <benchmark/benchmark.h>

#include <memory>

#include "lightwarp/context.hpp"
#include "lightwarp/frame_loop.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/render_graph_compiler.hpp"
#include "lightwarp/shader.hpp"

namespace {

lw::Context& context() {
    static lw::Context instance;
    return instance;
}

lw::ShaderCompiler& compiler() {
    static lw::ShaderCompiler instance({LIGHTWARP_SOURCE_DIR "/tests/shaders"}, {});
    return instance;
}

// A chain: each pass reads the previous image and the one before it (so lifetimes
// overlap pairwise and aliasing has work to do) and writes a new one.
void declareChain(lw::RenderGraph& graph, int passes, const lw::ComputePipeline* pipeline) {
    graph.clear();
    graph.setOutputExtent({64, 64});
    for (int i = 0; i < passes; ++i) {
        const std::string out = "image" + std::to_string(i);
        const std::string a = "image" + std::to_string(std::max(0, i - 1));
        const std::string b = "image" + std::to_string(std::max(0, i - 2));
        graph.addPass("pass" + std::to_string(i), lw::PassQueue::Compute, [&](lw::PassBuilder& builder) {
            if (i > 0) {
                builder.readImage(a, lw::ResourceUse::StorageRead);
                if (b != a) builder.readImage(b, lw::ResourceUse::StorageRead);
            }
            const lw::ImageHandle target = builder.createImage(
                out, {lw::ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT}, lw::ResourceUse::StorageWrite);
            return [pipeline, target](lw::PassContext& ctx) {
                if (!pipeline) return;
                const float k[4] = {1, 2, 3, 4};
                pipeline->dispatchBytes(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("target", target)}, k, sizeof k, 8, 8, 1);
            };
        });
    }
    graph.markOutput("image" + std::to_string(passes - 1));
}

void CompileChain(benchmark::State& state) {
    lw::RenderGraph graph(context());
    const int passes = static_cast<int>(state.range(0));
    for (auto _ : state) {
        state.PauseTiming();
        declareChain(graph, passes, nullptr);
        state.ResumeTiming();
        graph.compile();
    }
    state.counters["passes"] = passes;
    state.counters["memory_blocks"] = graph.statistics().memoryBlocks;
}
BENCHMARK(CompileChain)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

// The same chain as a declaration, compiled against a device that answers from tables.
void PlanChain(benchmark::State& state) {
    const int passes = static_cast<int>(state.range(0));
    lw::GraphDeclaration declaration;
    declaration.outputExtent = {64, 64};
    for (int i = 0; i < passes; ++i) {
        lw::PassDeclaration pass{"pass" + std::to_string(i), lw::PassQueue::Compute, {}, false};
        for (int back : {1, 2})
            if (i - back >= 0 && (back == 1 || i > 1))
                pass.uses.push_back({lw::UseDeclaration::Kind::Read,
                                     "image" + std::to_string(i - back),
                                     {},
                                     lw::ResourceUse::StorageRead,
                                     0,
                                     {}});
        pass.uses.push_back({lw::UseDeclaration::Kind::Create,
                             "image" + std::to_string(i),
                             {},
                             lw::ResourceUse::StorageWrite,
                             0,
                             lw::TransientImageDesc{lw::ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT}});
        declaration.passes.push_back(std::move(pass));
    }
    declaration.outputs = {"image" + std::to_string(passes - 1)};
    const lw::DeviceSupport device{
        [](VkFormat) { return VkFormatFeatureFlags(~0u); },
        [](const lw::PhysicalResource& physical) {
            return VkMemoryRequirements{VkDeviceSize(physical.image.width) * physical.image.height * 16, 256, 1};
        }};
    size_t blocks = 0;
    for (auto _ : state) blocks = lw::compileGraph(declaration, device).blocks.size();
    state.counters["passes"] = passes;
    state.counters["memory_blocks"] = double(blocks);
}
BENCHMARK(PlanChain)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

void RecordAndSubmit10Passes(benchmark::State& state) {
    lw::ComputePipeline pipeline(context(), compiler(), "graph_fill.comp");
    lw::RenderGraph graph(context());
    declareChain(graph, 10, &pipeline);
    lw::FrameLoop loop(context());
    graph.compile();
    double recordMs = 0;
    for (auto _ : state) {
        loop.renderFrame(graph);
        recordMs += loop.lastCpuRecordMs();
        state.PauseTiming();
        loop.finish();  // GPU time stays outside the measurement
        state.ResumeTiming();
    }
    state.counters["record_submit_ms"] = benchmark::Counter(recordMs / double(state.iterations()));
}
BENCHMARK(RecordAndSubmit10Passes)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
