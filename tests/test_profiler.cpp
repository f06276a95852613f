// Timestamp profiling through the frame loop: passes of known relative cost are ranked by
// it, times are positive and grow with the work, and the trace has one event per pass
// per frame. Ratios within one run only: no absolute time is asserted.
#include <algorithm>
#include <limits>

#include "gpu_test.hpp"
#include "lightwarp/frame_loop.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/timing_stats.hpp"

namespace lw {
namespace {

using ProfilerTest = test::GpuTest;

TEST_F(ProfilerTest, PassesOfKnownCostAreRankedAndTraced) {
    if (!context().timestampsSupported()) GTEST_SKIP() << "the device has no timestamps";
    ComputePipeline fill(context(), compiler(), "graph_fill.comp");
    ComputePipeline busy(context(), compiler(), "graph_busy.comp");
    RenderGraph graph(context());
    graph.setOutputExtent({128, 128});
    graph.addPass("fill", PassQueue::Compute, [&](PassBuilder& b) {
        const ImageHandle v0 =
            b.createImage("v0", {ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT}, ResourceUse::StorageWrite);
        return [&fill, v0](PassContext& ctx) {
            const float k[4] = {0.01f, 0.02f, 0.5f, 0.0f};
            fill.dispatchBytes(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("target", v0)}, k, sizeof k, 128, 128, 1);
        };
    });
    const uint32_t work[] = {100, 400, 200};  // 1x, 4x, 2x: declared out of order on purpose
    for (int i = 0; i < 3; ++i) {
        const std::string in = "v" + std::to_string(i), out = "v" + std::to_string(i + 1);
        const uint32_t iterations = work[i];
        graph.addPass("busy" + std::to_string(iterations), PassQueue::Compute, [&](PassBuilder& b) {
            const ImageHandle value = b.modifyImage(in, out);
            return [&busy, value, iterations](PassContext& ctx) {
                busy.dispatch(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("value", value)}, iterations, 128, 128);
            };
        });
    }
    graph.markOutput("v3");

    FrameLoop loop(context());
    const uint32_t frames = 7;
    for (uint32_t i = 0; i < frames; ++i) loop.renderFrame(graph);
    loop.finish();
    const ProfileCapture& capture = loop.profiler().capture();
    ASSERT_EQ(capture.frames.size(), frames);
    ASSERT_EQ(capture.passNames, (std::vector<std::string>{"fill", "busy100", "busy400", "busy200"}));

    auto median = [&](size_t pass) {
        std::vector<double> times;
        for (const FrameTiming& frame : capture.frames) {
            EXPECT_GT(frame.passGpuMs[pass], 0.0) << capture.passNames[pass];
            times.push_back(frame.passGpuMs[pass]);
        }
        return summarize(times).median;
    };
    const double x1 = median(1), x4 = median(2), x2 = median(3);
    EXPECT_LT(x1, x2) << "2x the work must take longer than 1x";
    EXPECT_LT(x2, x4) << "4x the work must take longer than 2x";
    EXPECT_GT(x4 / x1, 2.0) << "4x the loop count costs well over twice as much (x1 " << x1 << " ms, x4 " << x4 << " ms)";
    for (const FrameTiming& frame : capture.frames) {
        double sum = 0;
        for (size_t p = 0; p < frame.passGpuMs.size(); ++p) {
            sum += frame.passGpuMs[p];
            if (p > 0) {
                EXPECT_GE(frame.passGpuStartMs[p], frame.passGpuStartMs[p - 1] + frame.passGpuMs[p - 1] - 1e-6);
            }
        }
        EXPECT_GE(frame.frameGpuMs, sum - 1e-6) << "the frame spans its passes";
        EXPECT_GT(frame.cpuRecordMs, 0.0);
    }

    const nlohmann::json trace = nlohmann::json::parse(toChromeTrace(capture).dump());
    size_t gpuEvents = 0;
    for (const auto& event : trace["traceEvents"])
        if (event["ph"] == "X" && event["tid"] == 1) ++gpuEvents;
    EXPECT_EQ(gpuEvents, frames * capture.passNames.size());
}

// The same ranking when no barrier separates the passes: three independent passes, each on
// its own image, recorded back to back.
TEST_F(ProfilerTest, IndependentPassesAreEachTimed) {
    if (!context().timestampsSupported()) GTEST_SKIP() << "the device has no timestamps";
    ComputePipeline busy(context(), compiler(), "graph_busy.comp");
    RenderGraph graph(context());
    graph.setOutputExtent({128, 128});
    const uint32_t work[] = {100, 400, 200};
    for (const uint32_t iterations : work) {
        const std::string out = "s" + std::to_string(iterations);
        graph.addPass("solo" + std::to_string(iterations), PassQueue::Compute, [&](PassBuilder& b) {
            const ImageHandle value =
                b.createImage(out, {ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT}, ResourceUse::StorageWrite);
            return [&busy, value, iterations](PassContext& ctx) {
                busy.dispatch(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("value", value)}, iterations, 128, 128);
            };
        });
        graph.markOutput(out);
    }
    FrameLoop loop(context());
    for (int i = 0; i < 30; ++i) loop.renderFrame(graph);
    loop.finish();
    const ProfileCapture& capture = loop.profiler().capture();
    ASSERT_EQ(capture.passNames, (std::vector<std::string>{"lead", "heavy", "light", "join"}));
    // A busy machine only ever adds time: each pass's fastest frame is its own cost, and the
    // best-covered frame shows what the timestamps leave out when nothing else intervenes.
    std::vector<double> fastest(capture.passNames.size(), std::numeric_limits<double>::infinity());
    double bestCovered = 0.0;
    for (const FrameTiming& frame : capture.frames) {
        double sum = 0;
        for (size_t pass = 0; pass < fastest.size(); ++pass) {
            fastest[pass] = std::min(fastest[pass], frame.passGpuMs[pass]);
            sum += frame.passGpuMs[pass];
        }
        bestCovered = std::max(bestCovered, sum / frame.frameGpuMs);
    }
    EXPECT_GT(fastest[1] / fastest[2], 2.0) << "heavy " << fastest[1] << " ms, light " << fastest[2] << " ms";
    EXPECT_GT(fastest[2] / fastest[0], 1.2) << "light " << fastest[2] << " ms, lead " << fastest[0] << " ms";
    EXPECT_GT(bestCovered, 0.9) << "share of the frame inside the passes' timestamps";
}

}  // namespace
}  // namespace lw
