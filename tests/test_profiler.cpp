// Timestamp profiling through the frame loop: passes of known relative cost are ranked by
// it, times are positive and grow with the work, and the trace has one event per pass
// per frame. Ratios within one run only: no absolute time is asserted.
#include <algorithm>
#include <limits>
#include <vector>

#include "gpu_test.hpp"
#include "lightwarp/frame_loop.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {
namespace {

using ProfilerTest = test::GpuTest;

// A busy machine only ever adds time, so each pass's fastest of many frames is its own cost.
constexpr int kFrames = 30;
std::vector<double> fastestPassTimes(const ProfileCapture& capture) {
    std::vector<double> fastest(capture.passNames.size(), std::numeric_limits<double>::infinity());
    for (const FrameTiming& frame : capture.frames)
        for (size_t pass = 0; pass < fastest.size(); ++pass) fastest[pass] = std::min(fastest[pass], frame.passGpuMs[pass]);
    return fastest;
}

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
    const uint32_t frames = kFrames;
    for (uint32_t i = 0; i < frames; ++i) loop.renderFrame(graph);
    loop.finish();
    const ProfileCapture& capture = loop.profiler().capture();
    ASSERT_EQ(capture.frames.size(), frames);
    ASSERT_EQ(capture.passNames, (std::vector<std::string>{"fill", "busy100", "busy400", "busy200"}));

    for (const FrameTiming& frame : capture.frames)
        for (size_t pass = 0; pass < capture.passNames.size(); ++pass)
            EXPECT_GT(frame.passGpuMs[pass], 0.0) << capture.passNames[pass];
    const std::vector<double> fastest = fastestPassTimes(capture);
    const double x1 = fastest[1], x4 = fastest[2], x2 = fastest[3];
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
    for (int i = 0; i < kFrames; ++i) loop.renderFrame(graph);
    loop.finish();
    const ProfileCapture& capture = loop.profiler().capture();
    ASSERT_EQ(capture.passNames, (std::vector<std::string>{"solo100", "solo400", "solo200"}));
    const std::vector<double> fastest = fastestPassTimes(capture);
    EXPECT_LT(fastest[0], fastest[2]) << "2x the work must take longer than 1x";
    EXPECT_LT(fastest[2], fastest[1]) << "4x the work must take longer than 2x";
    EXPECT_GT(fastest[1] / fastest[0], 2.0) << "x1 " << fastest[0] << " ms, x4 " << fastest[1] << " ms";
}

// The pattern of the curvature pyramid: a pass, then two passes that both read its output
// (one barrier before the pair, none between them), then a pass reading both. Each pass's
// work must show in its own time, and the passes must account for the frame: no work may fall
// between the timestamps. (With a raster pass in the frame, see
// ShapeAnalysisTest.EveryPyramidPassShowsItsWorkInTheProfile.)
TEST_F(ProfilerTest, PassesAccountForTheFrame) {
    if (!context().timestampsSupported()) GTEST_SKIP() << "the device has no timestamps";
    ComputePipeline busy(context(), compiler(), "graph_busy.comp");
    RenderGraph graph(context());
    graph.setOutputExtent({128, 128});
    const TransientImageDesc desc{ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT};
    const auto addBusy = [&](const std::string& name, std::vector<std::string> reads, const std::string& out,
                             uint32_t iterations) {
        graph.addPass(name, PassQueue::Compute, [&, reads](PassBuilder& b) {
            for (const std::string& read : reads) b.readImage(read, ResourceUse::StorageRead);
            const ImageHandle value = b.createImage(out, desc, ResourceUse::StorageWrite);
            return [&busy, value, iterations](PassContext& ctx) {
                busy.dispatch(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("value", value)}, iterations, 128, 128);
            };
        });
    };
    addBusy("lead", {}, "a", 50);
    addBusy("heavy", {"a"}, "h", 400);
    addBusy("light", {"a"}, "l", 100);
    addBusy("join", {"h", "l"}, "j", 50);
    graph.markOutput("j");
    FrameLoop loop(context());
    for (int i = 0; i < kFrames; ++i) loop.renderFrame(graph);
    loop.finish();
    const ProfileCapture& capture = loop.profiler().capture();
    ASSERT_EQ(capture.passNames, (std::vector<std::string>{"lead", "heavy", "light", "join"}));
    const std::vector<double> fastest = fastestPassTimes(capture);
    // The best-covered frame: what the timestamps leave out when nothing else intervenes.
    double covered = 0.0;
    for (const FrameTiming& frame : capture.frames) {
        double sum = 0;
        for (const double ms : frame.passGpuMs) sum += ms;
        covered = std::max(covered, sum / frame.frameGpuMs);
    }
    EXPECT_GT(fastest[1] / fastest[2], 2.0) << "heavy " << fastest[1] << " ms, light " << fastest[2] << " ms";
    EXPECT_GT(fastest[2] / fastest[0], 1.2) << "light " << fastest[2] << " ms, lead " << fastest[0] << " ms";
    EXPECT_GT(covered, 0.9) << "share of the frame inside the passes' timestamps";
}

}  // namespace
}  // namespace lw
