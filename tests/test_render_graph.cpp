// Render graph: results through barriers (RAW, WAR, WAW, layout changes) under
// synchronization validation, a removed barrier that validation must catch, aliasing,
// culling, ordering, cached passes and the declaration errors.
#include <cmath>
#include <random>
#include <type_traits>

#include "gpu_test.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/frame_loop.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {
namespace {

constexpr VkFormat kFormat = VK_FORMAT_R32G32B32A32_SFLOAT;

struct Fill {
    float a, b, c, d;
    double at(int x, int y, int channel) const {
        switch (channel) {
            case 0: return x * double(a) + y * double(b) + c;
            case 1: return x * double(d);
            case 2: return y;
            default: return 1.0;
        }
    }
};

class GraphTest : public test::GpuTest {
protected:
    void SetUp() override {
        test::GpuTest::SetUp();
        std::mt19937 random(test::testSeed());
        std::uniform_real_distribution<float> k(-2.0f, 2.0f);
        fillA = {k(random), k(random), k(random), k(random)};
        fillB = {k(random), k(random), k(random), k(random)};
        scale = k(random);
        width = std::uniform_int_distribution<uint32_t>(9, 40)(random);
        height = std::uniform_int_distribution<uint32_t>(9, 40)(random);
        graph = std::make_unique<RenderGraph>(context());
        graph->setOutputExtent({width, height});
    }
    void TearDown() override {
        graph.reset();
        test::GpuTest::TearDown();
    }

    void addFill(const std::string& pass, const std::string& target, const Fill& fill) {
        graph->addPass(pass, PassQueue::Compute, [&](PassBuilder& b) {
            const ImageHandle image = b.createImage(target, {ImageSize::relative(1.0f), kFormat}, ResourceUse::StorageWrite);
            return [this, image, fill](PassContext& ctx) {
                fillPipeline.dispatch(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("target", image)}, fill,
                                      ctx.outputExtent().width, ctx.outputExtent().height);
            };
        });
    }
    void addCombine(const std::string& pass, const std::string& first, const std::string& second, const std::string& result,
                    float factor, bool sampledSecond = false) {
        graph->addPass(pass, PassQueue::Compute, [&](PassBuilder& builder) {
            const ImageHandle firstImage = builder.readImage(first, ResourceUse::StorageRead);
            const ImageHandle secondImage =
                builder.readImage(second, sampledSecond ? ResourceUse::SampledRead : ResourceUse::StorageRead);
            const ImageHandle resultImage =
                builder.createImage(result, {ImageSize::relative(1.0f), kFormat}, ResourceUse::StorageWrite);
            return [=, this](PassContext& ctx) {
                const ComputePipeline& pipeline = sampledSecond ? combineSampledPipeline : combinePipeline;
                pipeline.dispatch(ctx.cmd(), ctx.descriptors(),
                                  {ctx.storageImage("first", firstImage),
                                   sampledSecond ? ctx.sampledImage("second", secondImage, sampler.handle())
                                                 : ctx.storageImage("second", secondImage),
                                   ctx.storageImage("result", resultImage)},
                                  factor, ctx.outputExtent().width, ctx.outputExtent().height);
            };
        });
    }
    void addAccumulate(const std::string& pass, const std::string& input, const std::string& output, float factor) {
        graph->addPass(pass, PassQueue::Compute, [&](PassBuilder& b) {
            const ImageHandle value = b.modifyImage(input, output);
            return [=, this](PassContext& ctx) {
                accumulatePipeline.dispatch(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("value", value)}, factor,
                                            ctx.outputExtent().width, ctx.outputExtent().height);
            };
        });
    }

    std::vector<float> readOutput(const std::string& name) {
        return fromBytes<float>(readImage(context(), graph->image(name), graph->finalLayout(name)));
    }
    template <class Expected>
    void expectImage(const std::string& name, Expected expected) {
        const auto texels = readOutput(name);
        ASSERT_EQ(texels.size(), size_t(width) * height * 4);
        for (uint32_t y = 0; y < height; ++y)
            for (uint32_t x = 0; x < width; ++x)
                for (int c = 0; c < 4; ++c) {
                    const double want = expected(int(x), int(y), c);
                    ASSERT_NEAR(texels[(y * width + x) * 4 + c], want, 1e-4 * (1 + std::abs(want)))
                        << name << " at (" << x << ", " << y << ") channel " << c;
                }
    }

    Fill fillA{}, fillB{};
    float scale = 1;
    uint32_t width = 0, height = 0;
    ComputePipeline fillPipeline{context(), compiler(), "graph_fill.comp"};
    ComputePipeline combinePipeline{context(), compiler(), "graph_combine.comp"};
    ComputePipeline combineSampledPipeline{context(), compiler(), "graph_combine.comp", {{"SAMPLED_SECOND", ""}}};
    ComputePipeline accumulatePipeline{context(), compiler(), "graph_accumulate.comp"};
    Sampler sampler{context(), false, false, "nearest"};
    std::unique_ptr<RenderGraph> graph;
};

TEST_F(GraphTest, ReadAfterWriteChainsGiveTheComposedFunction) {
    addFill("fillA", "a", fillA);
    addFill("fillB", "b", fillB);
    addCombine("combine", "a", "b", "ab", scale, /*sampledSecond=*/true);
    addCombine("final", "ab", "a", "result", 0.5f);
    graph->markOutput("result");
    graph->compile();
    graph->executeAndWait();
    graph->executeAndWait();  // a second frame: hazards across frames are covered too
    expectImage("result", [&](int x, int y, int c) {
        const double ab = fillA.at(x, y, c) * scale + fillB.at(x, y, c);
        return ab * 0.5 + fillA.at(x, y, c);
    });
}

TEST_F(GraphTest, WriteAfterReadAndWriteAfterWriteKeepTheirOrder) {
    addFill("fill", "v0", fillA);
    // "copy" reads v0 before "accumulate" overwrites the same memory (WAR); the second
    // accumulate writes it again (WAW).
    addCombine("copy", "v0", "v0", "snapshot", 1.0f);
    addAccumulate("accumulate1", "v0", "v1", scale);
    addAccumulate("accumulate2", "v1", "v2", 2.0f);
    addCombine("both", "v2", "snapshot", "result", 1.0f);
    graph->markOutput("result");
    graph->compile();
    graph->executeAndWait();
    EXPECT_TRUE(graph->sharesMemory("v0", "v2"));
    expectImage("result", [&](int x, int y, int c) {
        const double v = fillA.at(x, y, c);
        return ((v * scale + 1) * 2 + 1) + 2 * v;
    });
}

TEST_F(GraphTest, RasterThenComputeTransitionsLayouts) {
    const ShaderBinary vertex = compiler().compile("graph_raster.vert");
    const ShaderBinary fragment = compiler().compile("graph_raster.frag");
    GraphicsPipelineDesc desc{vertex, fragment, {}, {}, {kFormat}, VK_FORMAT_UNDEFINED, VK_CULL_MODE_NONE, false, "raster"};
    GraphicsPipeline raster(context(), desc);
    const float k = scale;
    graph->addPass("raster", PassQueue::Graphics, [&](PassBuilder& b) {
        const ImageHandle color = b.createImage("color", {ImageSize::relative(1.0f), kFormat}, ResourceUse::ColorAttachment);
        return [&, color](PassContext& ctx) {
            VkRenderingAttachmentInfo attachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
            attachment.imageView = ctx.image(color).view();
            attachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
            attachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
            attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
            VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
            rendering.renderArea = {{0, 0}, {width, height}};
            rendering.layerCount = 1;
            rendering.colorAttachmentCount = 1;
            rendering.pColorAttachments = &attachment;
            vkCmdBeginRendering(ctx.cmd(), &rendering);
            vkCmdBindPipeline(ctx.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, raster.handle());
            VkViewport viewport{0, 0, float(width), float(height), 0, 1};
            VkRect2D scissor{{0, 0}, {width, height}};
            vkCmdSetViewport(ctx.cmd(), 0, 1, &viewport);
            vkCmdSetScissor(ctx.cmd(), 0, 1, &scissor);
            raster.layout().pushConstants(ctx.cmd(), &k, sizeof k);
            vkCmdDraw(ctx.cmd(), 3, 1, 0, 0);
            vkCmdEndRendering(ctx.cmd());
        };
    });
    addFill("fill", "a", fillA);
    addCombine("sample", "a", "color", "sampled", 1.0f, /*sampledSecond=*/true);
    addCombine("load", "sampled", "color", "result", scale);  // color again, now as a storage image
    graph->markOutput("result");
    graph->compile();
    graph->executeAndWait();
    graph->executeAndWait();
    expectImage("result", [&](int x, int y, int c) {
        const double color = c == 0 ? x * double(k) : c == 1 ? y * double(k) : c == 2 ? k : 1.0;
        return (fillA.at(x, y, c) + color) * scale + color;
    });
}

TEST_F(GraphTest, RemovingADerivedBarrierIsCaughtBySynchronizationValidation) {
    addFill("fill", "a", fillA);
    addFill("fillB", "b", fillB);
    addCombine("combine", "a", "b", "result", 1.0f);
    graph->markOutput("result");
    graph->compile();
    graph->removePlannedBarrierForTesting("combine", "a");
    graph->executeAndWait();
    context().waitIdle();
    EXPECT_GT(context().validationMessageCount(), 0u) << "a read-after-write without its barrier went unreported";
    bool mentionsHazard = false;
    for (const std::string& message : context().validationMessages())
        mentionsHazard |= message.find("SYNC-HAZARD") != std::string::npos;
    EXPECT_TRUE(mentionsHazard);
    context().resetValidationMessages();  // the hazard was the point of this test
}

TEST_F(GraphTest, TransientsWithDisjointLifetimesShareMemoryAndStayCorrect) {
    // t1 is dead once mid1 exists; t2 is born after that: they may share memory.
    addFill("fill1", "t1", fillA);
    addCombine("mid1", "t1", "t1", "m1", scale);
    addFill("fill2", "t2", fillB);
    addCombine("mid2", "m1", "t2", "m2", 1.0f);
    addCombine("final", "m2", "m2", "result", 0.5f);
    graph->markOutput("result");
    graph->compile();
    // Declaration order already puts fill2 after mid1: t1 dies before t2 is born.
    EXPECT_TRUE(graph->sharesMemory("t1", "t2"));
    EXPECT_FALSE(graph->sharesMemory("t1", "m1")) << "overlapping lifetimes must not alias";
    EXPECT_FALSE(graph->sharesMemory("m1", "t2"));
    EXPECT_FALSE(graph->sharesMemory("result", "t1")) << "an output outlives the frame";
    EXPECT_LT(graph->statistics().allocatedBytes, graph->statistics().transientBytes);
    graph->executeAndWait();
    graph->executeAndWait();
    expectImage("result", [&](int x, int y, int c) {
        const double m1 = fillA.at(x, y, c) * scale + fillA.at(x, y, c);
        const double m2 = m1 + fillB.at(x, y, c);
        return m2 * 0.5 + m2;
    });
}

TEST_F(GraphTest, CullsWhatNoOutputNeedsAndOrdersByDependencies) {
    // Declared consumers-first: the graph must reorder them.
    addCombine("final", "ab", "a", "result", 1.0f);
    addCombine("combine", "a", "b", "ab", scale);
    addFill("unused", "orphan", fillB);
    addFill("fillB", "b", fillB);
    addFill("fillA", "a", fillA);
    graph->markOutput("result");
    graph->compile();
    std::vector<std::string> order;
    for (const auto& pass : graph->orderedPasses()) order.push_back(pass.name);
    EXPECT_EQ(order, (std::vector<std::string>{"fillB", "fillA", "combine", "final"}));
    EXPECT_EQ(graph->culledPasses(), (std::vector<std::string>{"unused"}));
    const std::string dot = graph->toDot();
    EXPECT_NE(dot.find("unused\\n(culled)"), std::string::npos) << dot;
    EXPECT_NE(dot.find("\"res:a\" -> \"pass:combine\""), std::string::npos) << dot;
    graph->executeAndWait();
    expectImage("result", [&](int x, int y, int c) { return fillA.at(x, y, c) * scale + fillB.at(x, y, c) + fillA.at(x, y, c); });
}

// Every frame a resize, a rebuild with other passes, or a rebuild with another parameter,
// while three frames are in flight: what a recompile replaces must outlive the frames that
// use it (validation reports an object destroyed in use), and the result is still right.
TEST_F(GraphTest, AChangeEveryFrameWithThreeFramesInFlightIsSafe) {
    FrameLoop loop(context(), 3);
    auto declare = [&](bool bump, float factor) {
        graph->clear();
        addFill("fill", "a", fillA);
        if (bump) addAccumulate("bump", "a", "a2", factor);
        addCombine("final", bump ? "a2" : "a", bump ? "a2" : "a", "result", 0.5f);
        graph->markOutput("result");
    };
    declare(false, 1.0f);
    size_t mostRetired = 0;
    for (uint32_t frame = 0; frame < 100; ++frame) {
        if (frame % 3 == 0) graph->setOutputExtent({width + frame % 7, height + frame % 5});
        if (frame % 3 == 1) declare(frame % 2 == 0, 1.0f);
        if (frame % 3 == 2) declare(true, float(frame));
        loop.renderFrame(*graph);
        EXPECT_FALSE(graph->needsCompile());
        mostRetired = std::max(mostRetired, graph->retiredCount());
    }
    graph->setOutputExtent({width, height});
    declare(true, scale);
    loop.renderFrame(*graph);
    loop.finish();
    EXPECT_EQ(graph->statistics().compileCount, 101u);
    expectImage("result", [&](int x, int y, int c) { return 1.5 * (fillA.at(x, y, c) * scale + 1); });
    // Retired objects are released as their frames complete, not kept: at most two
    // retirements (clear, compile) per frame for three frames in flight, and the next frame
    // after every frame completed releases everything.
    EXPECT_LE(mostRetired, 8u);
    loop.renderFrame(*graph);
    EXPECT_EQ(graph->retiredCount(), 0u);
    loop.finish();
}

// Caching: fills whose state did not change are not recorded, and what they made is read
// again from persistent memory (read after write across frames, under synchronization
// validation, with three frames in flight): the fills' parameters change behind their
// backs, so a fill that ran would show. A changed state runs the fill and what reads it.
TEST_F(GraphTest, CachedPassesKeepTheirOutputsUntilTheirStateOrInputsChange) {
    Fill liveA = fillA, liveB = fillB;
    uint64_t stateA = 1, stateB = 1;
    const auto addCachedFill = [&](const std::string& pass, const std::string& target, const Fill& fill, const uint64_t& state) {
        graph->addPass(pass, PassQueue::Compute, [&](PassBuilder& b) {
            b.cacheWhileUnchanged([&state] { return state; });
            const ImageHandle image = b.createImage(target, {ImageSize::relative(1.0f), kFormat}, ResourceUse::StorageWrite);
            return [this, image, &fill](PassContext& ctx) {
                fillPipeline.dispatch(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("target", image)}, fill,
                                      ctx.outputExtent().width, ctx.outputExtent().height);
            };
        });
    };
    addCachedFill("fillA", "a", liveA, stateA);
    addCachedFill("fillB", "b", liveB, stateB);
    addCombine("combine", "a", "b", "ab", scale, /*sampledSecond=*/true);  // not cacheable: runs every frame
    addFill("scratch", "s", fillB);                                        // a transient that could alias a or b
    addCombine("final", "s", "ab", "result", 0.0f);
    graph->markOutput("result");
    graph->compile();
    EXPECT_FALSE(graph->sharesMemory("a", "s"));
    EXPECT_FALSE(graph->sharesMemory("b", "s"));
    FrameLoop loop(context(), 3);
    const auto expectResult = [&](const Fill& a, const Fill& b) {
        loop.finish();
        expectImage("result", [&](int x, int y, int c) { return a.at(x, y, c) * scale + b.at(x, y, c); });
    };
    loop.renderFrame(*graph);
    EXPECT_TRUE(graph->skippedPasses().empty());
    expectResult(fillA, fillB);
    liveA = {1, 2, 3, 4};
    liveB = {-1, 0.5f, 2, 1};
    for (int frame = 0; frame < 4; ++frame) loop.renderFrame(*graph);
    EXPECT_EQ(graph->skippedPasses(), (std::vector<std::string>{"fillA", "fillB"}));
    expectResult(fillA, fillB);  // the old fills, kept
    stateB = 2;
    loop.renderFrame(*graph);
    EXPECT_EQ(graph->skippedPasses(), std::vector<std::string>{"fillA"});
    expectResult(fillA, liveB);
    for (int frame = 0; frame < 3; ++frame) loop.renderFrame(*graph);
    expectResult(fillA, liveB);
    // Without caching every pass runs, and nothing else changes.
    graph->setCaching(false);
    loop.renderFrame(*graph);
    EXPECT_TRUE(graph->skippedPasses().empty());
    expectResult(liveA, liveB);
}

// A recomputed image (TransientImageDesc::recomputed) is not kept for its reader when the graph
// caches: it shares its memory with a later transient, which overwrites it every frame. So when
// only its reader's state changes, its writer runs again: the reader must see the writer's
// values of that frame, not the other transient's (three frames in flight, read after write).
TEST_F(GraphTest, ARecomputedImageIsRemadeWhenItsReaderRuns) {
    Fill liveA = fillA;
    uint64_t stateA = 1, stateReader = 1;
    graph->addPass("fillA", PassQueue::Compute, [&](PassBuilder& b) {
        b.cacheWhileUnchanged([&stateA] { return stateA; });
        const ImageHandle image =
            b.createImage("a", {ImageSize::relative(1.0f), kFormat, 1, false, /*recomputed=*/true}, ResourceUse::StorageWrite);
        return [this, image, &liveA](PassContext& ctx) {
            fillPipeline.dispatch(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("target", image)}, liveA,
                                  ctx.outputExtent().width, ctx.outputExtent().height);
        };
    });
    graph->addPass("reader", PassQueue::Compute, [&](PassBuilder& b) {  // ra = a * scale + a
        b.cacheWhileUnchanged([&stateReader] { return stateReader; });
        const ImageHandle first = b.readImage("a", ResourceUse::StorageRead);
        const ImageHandle result = b.createImage("ra", {ImageSize::relative(1.0f), kFormat}, ResourceUse::StorageWrite);
        return [this, first, result](PassContext& ctx) {
            combinePipeline.dispatch(
                ctx.cmd(), ctx.descriptors(),
                {ctx.storageImage("first", first), ctx.storageImage("second", first), ctx.storageImage("result", result)}, scale,
                ctx.outputExtent().width, ctx.outputExtent().height);
        };
    });
    addFill("scratch", "s", fillB);                  // not cacheable: rewrites its memory every frame
    addCombine("final", "s", "ra", "result", 0.0f);  // result = ra, after a's last use
    graph->markOutput("result");
    graph->compile();
    EXPECT_TRUE(graph->sharesMemory("a", "s")) << "a recomputed image is not kept";
    FrameLoop loop(context(), 3);
    const auto expectResult = [&](const Fill& a) {
        loop.finish();
        expectImage("result", [&](int x, int y, int c) { return a.at(x, y, c) * scale + a.at(x, y, c); });
    };
    loop.renderFrame(*graph);
    expectResult(fillA);
    liveA = {1, 2, 3, 4};  // behind fillA's back: seen only when it runs again
    for (int frame = 0; frame < 3; ++frame) loop.renderFrame(*graph);
    EXPECT_EQ(graph->skippedPasses(), (std::vector<std::string>{"fillA", "reader"}));
    expectResult(fillA);  // ra kept
    stateReader = 2;
    loop.renderFrame(*graph);
    EXPECT_TRUE(graph->skippedPasses().empty()) << "the reader ran, so its recomputed input's writer did";
    expectResult(liveA);
    for (int frame = 0; frame < 3; ++frame) loop.renderFrame(*graph);
    expectResult(liveA);
}

// A history (keepContent) holds what its pass left last frame, with caching or without, while
// frames overlap (three in flight, read after write across frames: the barriers are proven by
// the values and by synchronization validation); new memory (a recompile after a resize)
// starts it again and says so.
TEST_F(GraphTest, AHistoryKeepsWhatItsPassLeftUntilItsMemoryIsNew) {
    std::vector<bool> kept;  // keptFromLastFrame, per recorded frame
    graph->addPass("history", PassQueue::Compute, [&](PassBuilder& b) {
        const ImageHandle value =
            b.createImage("h", {ImageSize::relative(1.0f), kFormat, 1, /*keepContent=*/true}, ResourceUse::StorageReadWrite);
        return [this, value, &kept](PassContext& ctx) {
            kept.push_back(ctx.keptFromLastFrame(value));
            const Extent extent = ctx.outputExtent();
            if (kept.back())
                accumulatePipeline.dispatch(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("value", value)}, scale, extent.width,
                                            extent.height);
            else
                fillPipeline.dispatch(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("target", value)}, fillA, extent.width,
                                      extent.height);
        };
    });
    addCombine("copy", "h", "h", "r", 0.0f);  // r = h, h's last use
    // After it, a transient as large as h: it would share h's memory if h were not kept.
    graph->addPass("scratch", PassQueue::Compute, [&](PassBuilder& b) {
        b.readImage("r", ResourceUse::StorageRead);  // orders it after h's last use
        const ImageHandle image = b.createImage("s", {ImageSize::relative(1.0f), kFormat}, ResourceUse::StorageWrite);
        return [this, image](PassContext& ctx) {
            fillPipeline.dispatch(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("target", image)}, fillB,
                                  ctx.outputExtent().width, ctx.outputExtent().height);
        };
    });
    addCombine("final", "s", "r", "result", 0.0f);  // result = h
    graph->markOutput("result");
    // After k frames from a fresh start: fill * scale^(k-1) + scale^(k-2) + ... + 1.
    const auto expectFrames = [&](int frames) {
        expectImage("result", [&](int x, int y, int c) {
            double value = fillA.at(x, y, c);
            for (int k = 1; k < frames; ++k) value = value * scale + 1.0;
            return value;
        });
    };
    for (const bool caching : {true, false}) {
        SCOPED_TRACE(caching ? "caching" : "not caching");
        graph->setCaching(caching);
        graph->setOutputExtent({width, height});
        graph->compile();
        EXPECT_FALSE(graph->sharesMemory("h", "s"));
        kept.clear();
        {
            FrameLoop loop(context(), 3);
            for (int frame = 0; frame < 5; ++frame) loop.renderFrame(*graph);
            loop.finish();
        }
        EXPECT_EQ(kept, (std::vector<bool>{false, true, true, true, true}));
        expectFrames(5);
        // A resize recompiles into new memory: the history starts again.
        width += 3;
        graph->setOutputExtent({width, height});
        graph->compile();
        kept.clear();
        {
            FrameLoop loop(context(), 3);
            for (int frame = 0; frame < 2; ++frame) loop.renderFrame(*graph);
            loop.finish();
        }
        EXPECT_EQ(kept, (std::vector<bool>{false, true}));
        expectFrames(2);
    }
}

TEST_F(GraphTest, RecordingAGraphWhoseDeclarationsChangedIsAnError) {
    addFill("fill", "a", fillA);
    graph->markOutput("a");
    EXPECT_THROW(graph->executeAndWait(), Error);
    graph->compile();
    graph->executeAndWait();
    graph->setOutputExtent({width + 1, height});
    try {
        graph->executeAndWait();
        ADD_FAILURE() << "a graph whose extent changed was recorded without a compile";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("compile"), std::string::npos) << error.what();
    }
}

std::string compileError(RenderGraph& graph) {
    try {
        graph.compile();
    } catch (const Error& error) {
        return error.what();
    }
    return "";
}

TEST_F(GraphTest, DeclarationErrorsNameThePassAndTheResource) {
    addCombine("loop1", "y", "y", "x", 1.0f);
    addCombine("loop2", "x", "x", "y", 1.0f);
    graph->markOutput("x");
    EXPECT_NE(compileError(*graph).find("cycle between passes"), std::string::npos) << compileError(*graph);
    EXPECT_NE(compileError(*graph).find("loop1"), std::string::npos);

    graph->clear();
    addCombine("reader", "missing", "missing", "x", 1.0f);
    graph->markOutput("x");
    EXPECT_NE(compileError(*graph).find("pass 'reader' reads 'missing', which no pass writes"), std::string::npos)
        << compileError(*graph);

    graph->clear();
    addFill("one", "x", fillA);
    addFill("two", "x", fillA);
    graph->markOutput("x");
    EXPECT_NE(compileError(*graph).find("pass 'two' creates 'x', which pass 'one' already writes"), std::string::npos)
        << compileError(*graph);

    graph->clear();
    graph->addPass("depthAsColor", PassQueue::Graphics, [](PassBuilder& b) {
        b.createImage("d", {ImageSize::relative(1.0f), VK_FORMAT_D32_SFLOAT}, ResourceUse::ColorAttachment);
        return nullptr;
    });
    graph->markOutput("d");
    EXPECT_NE(compileError(*graph).find("pass 'depthAsColor' uses 'd' as color attachment"), std::string::npos)
        << compileError(*graph);

    graph->clear();
    addFill("fill", "x", fillA);
    graph->markOutput("nothing");
    EXPECT_NE(compileError(*graph).find("output 'nothing'"), std::string::npos) << compileError(*graph);
}

TEST_F(GraphTest, StorageFormatMismatchWithTheShaderIsReported) {
    graph->addPass("wrongFormat", PassQueue::Compute, [this](PassBuilder& b) {
        const ImageHandle x =
            b.createImage("x", {ImageSize::relative(1.0f), VK_FORMAT_R16G16B16A16_SFLOAT}, ResourceUse::StorageWrite);
        return [this, x](PassContext& ctx) {
            fillPipeline.dispatch(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("target", x)}, fillA, 1, 1);
        };
    });
    graph->markOutput("x");
    graph->compile();
    try {
        graph->executeAndWait();
        FAIL() << "expected a format error";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("'target' is rgba32f in the shader but the bound image is rgba16f"),
                  std::string::npos)
            << error.what();
    }
}

// Handles are distinct types: an image cannot be bound where a buffer is expected.
static_assert(std::is_trivially_copyable_v<ImageHandle> && std::is_trivially_copyable_v<BufferHandle>);
static_assert(!std::is_convertible_v<ImageHandle, BufferHandle> && !std::is_convertible_v<BufferHandle, ImageHandle>);
static_assert(!std::is_constructible_v<BufferHandle, ImageHandle>);
static_assert(!std::is_invocable_v<decltype(&PassContext::buffer), const PassContext&, ImageHandle>);

std::string recordError(RenderGraph& graph) {
    try {
        graph.compile();
        graph.executeAndWait();
    } catch (const Error& error) {
        return error.what();
    }
    return "(no error)";
}

TEST_F(GraphTest, AHandleOfAnotherPassOrDeclarationIsAnErrorNamingPassAndResource) {
    EXPECT_FALSE(ImageHandle().valid());
    ImageHandle fillHandle;
    graph->addPass("fill", PassQueue::Compute, [&](PassBuilder& b) {
        fillHandle = b.createImage("a", {ImageSize::relative(1.0f), kFormat}, ResourceUse::StorageWrite);
        return nullptr;
    });
    // "reader" declares "a" but binds the handle "fill" got for it.
    const auto addReader = [&](ImageHandle bound) {
        graph->addPass("reader", PassQueue::Compute, [&, bound](PassBuilder& b) {
            b.readImage("a", ResourceUse::StorageRead);
            b.createImage("out", {ImageSize::relative(1.0f), kFormat}, ResourceUse::StorageWrite);
            return [bound](PassContext& ctx) { ctx.image(bound); };
        });
        graph->markOutput("out");
    };
    addReader(fillHandle);
    EXPECT_NE(recordError(*graph).find("pass 'reader' binds 'a' through a handle of pass 'fill'"), std::string::npos)
        << recordError(*graph);

    // The same handle after clear(): stale, though the new declaration has the same passes.
    const ImageHandle stale = fillHandle;
    graph->clear();
    addFill("fill", "a", fillA);
    addReader(stale);
    EXPECT_NE(
        recordError(*graph).find("pass 'reader' binds 'a' through a handle of pass 'fill' from before the graph's last clear()"),
        std::string::npos)
        << recordError(*graph);

    // One from another graph, and one no declaration returned.
    RenderGraph other(context());
    ImageHandle foreign;
    other.addPass("elsewhere", PassQueue::Compute, [&](PassBuilder& b) {
        foreign = b.createImage("a", {ImageSize::relative(1.0f), kFormat}, ResourceUse::StorageWrite);
        return nullptr;
    });
    for (const auto& [handle, expected] :
         {std::pair{foreign, "pass 'reader' binds an image handle from another render graph"},
          std::pair{ImageHandle(), "pass 'reader' binds an image handle that no declaration returned"}}) {
        graph->clear();
        addFill("fill", "a", fillA);
        addReader(handle);
        EXPECT_NE(recordError(*graph).find(expected), std::string::npos) << recordError(*graph);
    }
}

TEST_F(GraphTest, AResourceReadAsTheWrongKindIsACompileError) {
    addFill("fill", "a", fillA);
    graph->addPass("reader", PassQueue::Compute, [](PassBuilder& b) {
        b.readBuffer("a", ResourceUse::StorageRead);
        b.createBuffer("out", {16}, ResourceUse::StorageWrite);
        return nullptr;
    });
    graph->markOutput("out");
    EXPECT_NE(compileError(*graph).find("pass 'reader' declares 'a' as a buffer, but it is an image"), std::string::npos)
        << compileError(*graph);
}

}  // namespace
}  // namespace lw
