// Pluggable nodes and the JSON graph format: registration from outside the engine,
// parameter reflection and validation, checked parameter reads, the error messages for bad files, round trips,
// parameter changes that need no recompile, and the lightwarp pipeline changed every frame
// with three frames in flight.
#include <fstream>
#include <functional>
#include <random>
#include <set>

#include "gpu_test.hpp"
#include "lightwarp/camera.hpp"
#include "lightwarp/curvature_scale.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/frame_loop.hpp"
#include "lightwarp/gpu_scene.hpp"
#include "lightwarp/node_graph.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {
namespace {

// Test nodes, registered here like any third-party node: no engine change.
class FillNode : public Node {
public:
    static const NodeTypeInfo& typeInfo() {
        static const NodeTypeInfo info{
            "TestFill",
            "fills an image with a known function",
            {},
            {{"image", SlotKind::Image, "rgba32f function of the pixel"}},
            {{"gain", ParamType::Float, 1.0, -100.0, 100.0, {}, "multiplies the function", false},
             {"size", ParamType::Int, 0, 0, 4096, {}, "absolute size; 0 = the output size", true},
             {"mode", ParamType::Enum, "ramp", {}, {}, {"ramp", "flat"}, "which function", false},
             {"enabled", ParamType::Bool, true, {}, {}, {}, "unused flag", false},
             {"tint", ParamType::Vec3, nlohmann::json::array({1, 2, 3}), {}, {}, {}, "unused color", false},
             {"salt", ParamType::Int, 0, {}, {}, {}, "unused integer without a declared range", false},
             {"file", ParamType::Path, "", {}, {}, {}, "unused file name", false}}};
        return info;
    }
    void setup(NodeSetup& setup) override {
        if (!pipeline) pipeline = std::make_unique<ComputePipeline>(setup.context(), setup.compiler(), "graph_fill.comp");
        const std::string target = setup.output("image");
        const int size = param<int>("size");
        const ImageSize imageSize = size ? ImageSize::absolute(size, size) : ImageSize::relative(1.0f);
        setup.graph().addPass(setup.scoped(), PassQueue::Compute, [&](PassBuilder& b) {
            const ImageHandle targetImage =
                b.createImage(target, {imageSize, VK_FORMAT_R32G32B32A32_SFLOAT}, ResourceUse::StorageWrite);
            return [this, targetImage](PassContext& ctx) {
                const float gain = param<double>("gain");
                const float flat = param<std::string>("mode") == "flat" ? 0.0f : 1.0f;
                const float k[4] = {gain * flat, gain * flat, gain, 0};
                const auto& image = ctx.image(targetImage);
                pipeline->dispatchBytes(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("target", targetImage)}, k, sizeof k,
                                        image.width(), image.height(), 1);
            };
        });
    }
    std::unique_ptr<ComputePipeline> pipeline;
};
LW_REGISTER_NODE(FillNode)

class SumNode : public Node {
public:
    static const NodeTypeInfo& typeInfo() {
        static const NodeTypeInfo info{"TestSum",
                                       "a * scale + b",
                                       {{"a", SlotKind::Image, "first"}, {"b", SlotKind::Image, "second"}},
                                       {{"sum", SlotKind::Image, "the result"}},
                                       {{"scale", ParamType::Float, 1.0, {}, {}, {}, "scale of a", false}}};
        return info;
    }
    void setup(NodeSetup& setup) override {
        if (!pipeline) pipeline = std::make_unique<ComputePipeline>(setup.context(), setup.compiler(), "graph_combine.comp");
        const std::string a = setup.input("a"), b = setup.input("b"), sum = setup.output("sum");
        setup.graph().addPass(setup.scoped(), PassQueue::Compute, [&](PassBuilder& builder) {
            const ImageHandle first = builder.readImage(a, ResourceUse::StorageRead);
            const ImageHandle second = builder.readImage(b, ResourceUse::StorageRead);
            const ImageHandle result =
                builder.createImage(sum, {ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT}, ResourceUse::StorageWrite);
            return [this, first, second, result](PassContext& ctx) {
                const float scale = param<double>("scale");
                pipeline->dispatch(
                    ctx.cmd(), ctx.descriptors(),
                    {ctx.storageImage("first", first), ctx.storageImage("second", second), ctx.storageImage("result", result)},
                    scale, ctx.outputExtent().width, ctx.outputExtent().height);
            };
        });
    }
    std::unique_ptr<ComputePipeline> pipeline;
};
LW_REGISTER_NODE(SumNode)

// Derives its state from every parameter whenever one is set, as the lighting nodes do.
class SettingsNode : public Node {
public:
    static const NodeTypeInfo& typeInfo() {
        static const NodeTypeInfo info{
            "TestSettings",
            "derives its state from every parameter",
            {},
            {},
            {{"table", ParamType::Json, nlohmann::json::array({1, 2}), {}, {}, {}, "a JSON array of integers", false},
             {"shape", ParamType::Enum, "round", {}, {}, {"square", "round"}, "declared after the table", false}}};
        return info;
    }
    void setup(NodeSetup&) override {}
    std::vector<int> table;
    uint32_t shape = 0;
    int parameterSets = 0;

protected:
    void parameterSet(const ParamInfo&) override {
        table = param<std::vector<int>>("table");
        shape = enumIndex("shape");
        ++parameterSets;
    }
};
LW_REGISTER_NODE(SettingsNode)

namespace fs = std::filesystem;

constexpr const char* kGraph = R"({
  "lightwarp_graph": 1,
  "nodes": [
    {"name": "sum", "type": "TestSum", "params": {"scale": 2.5}},
    {"name": "f1", "type": "TestFill", "params": {"gain": 3}},
    {"name": "f2", "type": "TestFill", "params": {"mode": "flat", "gain": -1.5}},
    {"name": "spare", "type": "TestFill"}
  ],
  "connections": ["f1.image -> sum.a", "f2.image -> sum.b"],
  "outputs": ["sum.sum"]
})";

fs::path writeGraph(const std::string& text) {
    static int counter = 0;
    const fs::path file = test::makeTempDir("lightwarp-graphs") / ("graph" + std::to_string(counter++) + ".json");
    std::ofstream(file) << text;
    return file;
}

std::string loadError(const std::string& text) {
    const fs::path file = writeGraph(text);
    try {
        NodeGraph::load(file);
    } catch (const Error& error) {
        const std::string message = error.what();
        EXPECT_NE(message.find(file.string()), std::string::npos) << "the error names the file: " << message;
        return message;
    }
    ADD_FAILURE() << "expected an error for " << text;
    return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

TEST(NodeGraphFile, RoundTripGivesTheSameGraph) {
    const NodeGraph first = NodeGraph::load(writeGraph(kGraph));
    EXPECT_EQ(first.node("f1").param<double>("gain"), 3.0);
    EXPECT_EQ(first.node("spare").param<std::string>("mode"), "ramp") << "defaults fill missing parameters";
    const fs::path saved = test::makeTempDir("lightwarp-saved") / "saved.json";
    first.save(saved);
    const NodeGraph second = NodeGraph::load(saved);
    EXPECT_EQ(first.toJson(), second.toJson());
    EXPECT_EQ(second.connections().size(), 2u);
    EXPECT_EQ(second.outputs().front().text(), "sum.sum");
}

TEST(NodeGraphFile, BadFilesNameTheNodeSlotOrParameter) {
    EXPECT_NE(loadError("{ \"nodes\": [ ").find("malformed JSON"), std::string::npos);
    EXPECT_NE(loadError(replaced(kGraph, "\"TestSum\"", "\"NoSuchNode\"")).find("node 'sum': unknown node type 'NoSuchNode'"),
              std::string::npos);
    EXPECT_NE(
        loadError(replaced(kGraph, "f1.image -> sum.a", "f1.image -> sum.c")).find("node 'sum' (TestSum) has no input slot 'c'"),
        std::string::npos);
    EXPECT_NE(loadError(replaced(kGraph, "f1.image -> sum.a", "f1.picture -> sum.a")).find("has no output slot 'picture'"),
              std::string::npos);
    EXPECT_NE(loadError(replaced(kGraph, "{\"gain\": 3}", "{\"gain\": \"loud\"}")).find("node 'f1': parameter 'gain' = \"loud\""),
              std::string::npos);
    EXPECT_NE(loadError(replaced(kGraph, "{\"gain\": 3}", "{\"gain\": 300}")).find("parameter 'gain' = 300 out of range"),
              std::string::npos);
    EXPECT_NE(
        loadError(replaced(kGraph, "{\"gain\": 3}", "{\"volume\": 3}")).find("node 'f1' (TestFill) has no parameter 'volume'"),
        std::string::npos);
    EXPECT_NE(loadError(replaced(kGraph, "\"mode\": \"flat\"", "\"mode\": \"wavy\"")).find("is not one of ramp|flat"),
              std::string::npos);
    EXPECT_NE(loadError(replaced(kGraph, "\"f2.image -> sum.b\"", "\"f2.image -> sum.b\", \"sum.sum -> sum.a\""))
                  .find("input 'sum.a' is connected twice"),
              std::string::npos);
    EXPECT_NE(loadError(replaced(kGraph, ", \"f2.image -> sum.b\"", "")).find("input 'sum.b' is not connected"),
              std::string::npos);
    EXPECT_NE(loadError(replaced(kGraph, "\"outputs\": [\"sum.sum\"]", "\"outputs\": []")).find("no outputs"), std::string::npos);
}

TEST(NodeGraphFile, FormatVersionsLoadWithinTheMajorAndFailNamingBoth) {
    EXPECT_NO_THROW(NodeGraph::load(writeGraph(kGraph))) << "0.1's integer version 1 reads as 1.0";
    EXPECT_NO_THROW(NodeGraph::load(writeGraph(replaced(kGraph, "\"lightwarp_graph\": 1", "\"lightwarp_graph\": \"1.0\""))));
    for (const char* newer : {"\"1.1\"", "\"2.0\"", "2"}) {
        const std::string message =
            loadError(replaced(kGraph, "\"lightwarp_graph\": 1", std::string("\"lightwarp_graph\": ") + newer));
        const std::string shown = std::string(newer).find('.') == std::string::npos ? "2.0" : std::string(newer).substr(1, 3);
        EXPECT_NE(message.find("graph format " + shown + " is not readable"), std::string::npos) << message;
        EXPECT_NE(message.find("reads graph format 1.0 to 1.0"), std::string::npos) << message;
    }
    for (const char* malformed : {"\"1\"", "\"1.0.0\"", "\"one\"", "1.5", "null"})
        EXPECT_NE(loadError(replaced(kGraph, "\"lightwarp_graph\": 1", std::string("\"lightwarp_graph\": ") + malformed))
                      .find("'lightwarp_graph' must be a version \"MAJOR.MINOR\""),
                  std::string::npos)
            << malformed;
    const fs::path saved = test::makeTempDir("lightwarp-saved") / "versioned.json";
    NodeGraph::load(writeGraph(kGraph)).save(saved);
    std::ifstream in(saved);
    EXPECT_EQ(nlohmann::json::parse(in)["lightwarp_graph"], "1.0") << "files are written in the current version";
}

// docs/limits.md: the file size is checked before reading, the nesting depth while parsing.
TEST(NodeGraphFile, SizeAndNestingLimits) {
    const auto arraysInRoot = [](int levels) {
        return "{\"nodes\": [], \"x\": " + std::string(size_t(levels), '[') + std::string(size_t(levels), ']') + "}";
    };
    EXPECT_NE(loadError(arraysInRoot(kMaxGraphJsonDepth)).find("unknown key 'x'"), std::string::npos) << "at the limit";
    EXPECT_NE(loadError(arraysInRoot(kMaxGraphJsonDepth + 1)).find("JSON nested deeper than 64 levels"), std::string::npos);
    const std::string graph = kGraph;
    EXPECT_NO_THROW(NodeGraph::parse(graph + std::string(kMaxGraphFileBytes - graph.size(), ' '), "at the limit"));
    EXPECT_NE(loadError(graph + std::string(kMaxGraphFileBytes - graph.size() + 1, ' ')).find("graph file larger than 16 MiB"),
              std::string::npos);
}

TEST(NodeGraphFile, CycleIsReportedWithTheNodes) {
    const std::string cyclic = R"({"nodes": [{"name": "x", "type": "TestSum"}, {"name": "y", "type": "TestSum"},
        {"name": "f", "type": "TestFill"}],
      "connections": ["y.sum -> x.a", "f.image -> x.b", "x.sum -> y.a", "f.image -> y.b"], "outputs": ["x.sum"]})";
    const std::string message = loadError(cyclic);
    EXPECT_NE(message.find("cycle between nodes"), std::string::npos) << message;
    EXPECT_NE(message.find("x -> y -> x"), std::string::npos) << message;
}

TEST(NodeParams, TextValuesAreParsedByType) {
    NodeGraph graph = NodeGraph::load(writeGraph(kGraph));
    EXPECT_FALSE(graph.setParam("f1.gain=0.25", ""));
    EXPECT_EQ(graph.node("f1").param<double>("gain"), 0.25);
    EXPECT_TRUE(graph.setParam("f1.size=16", "")) << "size changes resources";
    graph.setParam("f1.tint=0.5,1,2", "");
    EXPECT_EQ(graph.node("f1").params()["tint"], nlohmann::json::array({0.5, 1.0, 2.0}));
    graph.setParam("f1.enabled=false", "");
    EXPECT_FALSE(graph.node("f1").param<bool>("enabled"));
    EXPECT_THROW(graph.setParam("f1.size=1.5", ""), Error);
    EXPECT_THROW(graph.setParam("nobody.gain=1", ""), Error);
    EXPECT_THROW(graph.setParam("f1.tint=1,2", ""), Error);
    // A path is the text as given, quotes, spaces and '=' included; JSON of another type is refused.
    graph.setParam("f1.file=scans/a b=1.png", "");
    EXPECT_EQ(graph.node("f1").param<std::string>("file"), "scans/a b=1.png");
    graph.setParam("f1.file=\"quoted\"", "");
    EXPECT_EQ(graph.node("f1").param<std::string>("file"), "\"quoted\"");
    try {
        graph.node("f1").setParam("file", 3);
        ADD_FAILURE() << "a number was taken as a path";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("'file'"), std::string::npos) << error.what();
        EXPECT_NE(std::string(error.what()).find("must be path"), std::string::npos) << error.what();
    }
}

// Nodes read ints as 32-bit: without a declared range, an int still has that one.
TEST(NodeParams, IntegersOutsideThe32BitRangeAreRefusedNamingTheParameter) {
    NodeGraph graph = NodeGraph::load(writeGraph(kGraph));
    graph.setParam("f1.salt=2147483647", "");
    EXPECT_EQ(graph.node("f1").param<int32_t>("salt"), 2147483647);
    graph.setParam("f1.salt=-2147483648", "");
    EXPECT_EQ(graph.node("f1").param<int32_t>("salt"), -2147483648LL);
    for (const char* value : {"2147483648", "-2147483649", "1e300", "9223372036854775808"}) {
        try {
            graph.setParam(std::string("f1.salt=") + value, "");
            ADD_FAILURE() << value << " was accepted";
        } catch (const Error& error) {
            EXPECT_NE(std::string(error.what()).find("parameter 'salt'"), std::string::npos) << error.what();
            EXPECT_NE(std::string(error.what()).find("32-bit"), std::string::npos) << error.what();
        }
    }
    EXPECT_EQ(graph.node("f1").param<int32_t>("salt"), -2147483648LL) << "a refused value leaves the last one";
}

// The error of `read`, which must throw lw::Error.
std::string readError(const std::function<void()>& read) {
    try {
        read();
    } catch (const Error& error) {
        return error.what();
    }
    ADD_FAILURE() << "the read did not throw";
    return "";
}

// A read that does not fit the declaration fails at once, naming the node and the parameter,
// instead of converting silently (a float read as an integer would truncate).
TEST(NodeParams, UndeclaredAndMistypedReadsNameTheNodeAndTheParameter) {
    const NodeGraph graph = NodeGraph::load(writeGraph(kGraph));
    const Node& node = graph.node("f1");
    EXPECT_EQ(node.param<int>("size"), 0);
    EXPECT_EQ(node.param<float>("gain"), 3.0f);
    EXPECT_EQ(node.param<std::string>("mode"), "ramp");
    EXPECT_TRUE(node.param<bool>("enabled"));
    EXPECT_EQ(node.param<std::vector<double>>("tint"), (std::vector<double>{1, 2, 3}));
    EXPECT_EQ(node.enumIndex("mode"), 0u);

    const std::string undeclared = readError([&] { node.param<double>("gian"); });
    EXPECT_NE(undeclared.find("node 'f1' (TestFill) has no parameter 'gian'"), std::string::npos) << undeclared;
    EXPECT_NE(undeclared.find("gain, size"), std::string::npos) << "it lists the parameters: " << undeclared;
    EXPECT_NE(readError([&] { node.enumIndex("shape"); }).find("has no parameter 'shape'"), std::string::npos);
    const std::vector<std::pair<std::function<void()>, std::string>> mistyped{
        {[&] { node.param<int>("gain"); }, "parameter 'gain' is declared float, read as an integer"},
        {[&] { node.param<double>("size"); }, "parameter 'size' is declared int, read as a floating-point number"},
        {[&] { node.param<bool>("salt"); }, "parameter 'salt' is declared int, read as bool"},
        {[&] { node.param<int>("enabled"); }, "parameter 'enabled' is declared bool, read as an integer"},
        {[&] { node.param<int>("mode"); }, "parameter 'mode' is declared enum, read as an integer"},
        {[&] { node.param<std::string>("tint"); }, "parameter 'tint' is declared vec3, read as a string"},
        {[&] { node.param<std::vector<double>>("gain"); }, "parameter 'gain' is declared float, read as a non-scalar type"},
        {[&] { node.enumIndex("gain"); }, "parameter 'gain' is declared float, read as an enum index"},
    };
    for (const auto& [read, expected] : mistyped) {
        const std::string message = readError(read);
        EXPECT_NE(message.find("node 'f1' (TestFill): " + expected), std::string::npos) << message;
    }
}

// parameterSet may read any parameter, at creation too; a Json value it cannot convert is
// refused like an invalid one, naming the parameter, and the previous value stays.
TEST(NodeParams, ParameterSetReadsEveryParameterAndRefusesAnUnconvertibleValue) {
    std::unique_ptr<Node> created = NodeRegistry::instance().create("TestSettings", "settings");
    auto& node = static_cast<SettingsNode&>(*created);
    EXPECT_EQ(node.parameterSets, 2) << "once per parameter";
    EXPECT_EQ(node.table, (std::vector<int>{1, 2}));
    EXPECT_EQ(node.shape, 1u) << "the enum declared after the first parameter is resolved for the first call";

    EXPECT_FALSE(node.setParam("table", nlohmann::json::array({4, 5, 6})));
    EXPECT_EQ(node.table, (std::vector<int>{4, 5, 6}));
    const std::string message = readError([&] { node.setParam("table", nlohmann::json::array({"four"})); });
    EXPECT_NE(message.find("node 'settings' (TestSettings): parameter 'table' = [\"four\"] does not convert"), std::string::npos)
        << message;
    EXPECT_EQ(node.params().at("table"), nlohmann::json::array({4, 5, 6})) << "the previous value stays";
    EXPECT_EQ(node.table, (std::vector<int>{4, 5, 6}));
}

using NodeGraphGpu = test::GpuTest;

TEST_F(NodeGraphGpu, BuildsCullsAndAppliesParametersWithoutRecompiling) {
    NodeGraph nodes = NodeGraph::load(writeGraph(kGraph));
    RenderGraph graph(context());
    const uint32_t width = 19, height = 13;
    graph.setOutputExtent({width, height});
    FrameInputs inputs;
    nodes.build(graph, context(), compiler(), inputs);
    graph.compile();
    EXPECT_EQ(graph.culledPasses(), (std::vector<std::string>{"spare"}));

    auto check = [&](double gain1, double gain2, double scale) {
        const auto texels = fromBytes<float>(readImage(context(), graph.image("sum.sum"), graph.finalLayout("sum.sum")));
        for (uint32_t y = 0; y < height; ++y)
            for (uint32_t x = 0; x < width; ++x) {
                const double f1 = x * gain1 + y * gain1 + gain1;  // ramp
                const double f2 = gain2;                          // flat
                ASSERT_NEAR(texels[(y * width + x) * 4], f1 * scale + f2, 1e-4) << x << "," << y;
            }
    };
    graph.executeAndWait();
    check(3.0, -1.5, 2.5);

    const uint64_t compiles = graph.statistics().compileCount;
    EXPECT_FALSE(nodes.setParam("sum.scale=-0.75", ""));
    EXPECT_FALSE(nodes.setParam("f1.gain=7", ""));
    graph.executeAndWait();
    EXPECT_EQ(graph.statistics().compileCount, compiles) << "no recompile for a parameter that changes no resource";
    check(7.0, -1.5, -0.75);
}

// The lightwarp pipeline, every frame a resize, a parameter that rebuilds, one that does
// not, or a scene swap, with three frames in flight: validation (synchronization included)
// reports any object destroyed while a frame uses it, and the last frame equals a fresh
// graph's render of the same settings.
// G-buffer -> shape analysis -> warped lighting -> tone map.
nlohmann::json pipelineGraph() {
    return nlohmann::json::parse(R"({
      "nodes": [{"name": "gbuffer", "type": "GBuffer"},
                {"name": "shape", "type": "ShapeAnalysis"},
                {"name": "lighting", "type": "WarpedLighting", "params": {"accumulate": false, "env_samples": 4}},
                {"name": "tonemap", "type": "ToneMap"}],
      "connections": ["gbuffer.normal -> shape.normal", "gbuffer.depth -> shape.depth",
                      "gbuffer.normal -> lighting.normal", "gbuffer.depth -> lighting.depth",
                      "gbuffer.albedo -> lighting.albedo", "shape.curvature -> lighting.curvature",
                      "lighting.color -> tonemap.color"],
      "outputs": ["tonemap.color"]})");
}

// Caching in the pipeline (docs/render_graph.md, "Caching"): with a still camera only the
// lighting and what follows run; a camera move runs every pass; an analysis parameter runs
// the analysis and what follows, not the G-buffer; a lighting one keeps both.
TEST_F(NodeGraphGpu, AStillCameraRunsTheLightingAndAMovedOneEveryPass) {
    const Scene scene = loadModel("torus");
    const GpuScene gpu(context(), scene);
    NodeGraph nodes = NodeGraph::fromJson(pipelineGraph(), "pipeline graph");
    FrameInputs inputs;
    inputs.scene = &gpu;
    inputs.camera = frameBounds(scene.bounds, Camera::Projection::Perspective, 1.0f);
    RenderGraph graph(context());
    graph.setOutputExtent({32, 24});
    nodes.build(graph, context(), compiler(), inputs);
    FrameLoop loop(context(), 2);
    const auto frame = [&] {
        ++inputs.frameNumber;
        loop.renderFrame(graph);
        std::set<std::string> nodesSkipped;
        for (const std::string& pass : graph.skippedPasses()) nodesSkipped.insert(pass.substr(0, pass.find('/')));
        return nodesSkipped;
    };
    EXPECT_EQ(frame(), std::set<std::string>{}) << "the first frame runs everything";
    EXPECT_EQ(frame(), (std::set<std::string>{"gbuffer", "shape"}));
    EXPECT_EQ(graph.skippedPasses().size(), graph.orderedPasses().size() - 4) << "every pass but lighting and tone map's three";
    inputs.camera.eye += glm::vec3(0.1f, 0.0f, 0.0f);
    EXPECT_EQ(frame(), std::set<std::string>{}) << "a camera move runs every pass";
    EXPECT_EQ(frame(), (std::set<std::string>{"gbuffer", "shape"}));
    EXPECT_FALSE(nodes.setParam("shape.scale=3", ""));
    EXPECT_EQ(frame(), std::set<std::string>{"gbuffer"});
    EXPECT_FALSE(nodes.setParam("lighting.strength=0.5", ""));
    EXPECT_EQ(frame(), (std::set<std::string>{"gbuffer", "shape"}));
    loop.finish();
}

TEST_F(NodeGraphGpu, ThePipelineSurvivesAChangeEveryFrameWithThreeFramesInFlight) {
    const nlohmann::json graphJson = pipelineGraph();
    const std::vector<std::string> models = proceduralModelNames();
    ASSERT_GE(models.size(), 2u);
    const Scene sceneA = loadModel(models[0]), sceneB = loadModel(models[1]);
    const GpuScene gpuA(context(), sceneA), gpuB(context(), sceneB);
    NodeGraph nodes = NodeGraph::fromJson(graphJson, "frames in flight graph");
    FrameInputs inputs;
    inputs.scene = &gpuA;
    inputs.camera = frameBounds(sceneA.bounds, Camera::Projection::Perspective, 1.0f);
    RenderGraph graph(context());
    Extent extent{24, 24};
    graph.setOutputExtent(extent);
    nodes.build(graph, context(), compiler(), inputs);
    FrameLoop loop(context(), 3);
    for (uint32_t frame = 0; frame < 100; ++frame) {
        inputs.frameNumber = 7;  // the same samples every frame: the result depends on the settings only
        bool rebuild = false;
        switch (frame % 4) {
            case 0: {  // resize: relative sizes follow; only a new number of pyramid levels needs a rebuild
                const Extent before = extent;
                extent = frame % 20 == 0 ? Extent{40, 36} : Extent{16 + frame % 13, 16 + frame % 11};
                graph.setOutputExtent(extent);
                rebuild = topPyramidLevel(extent.width, extent.height) != topPyramidLevel(before.width, before.height);
                break;
            }
            case 1:
                rebuild = nodes.setParam(std::string("shape.method=") + (frame % 8 == 1 ? "diffusion" : "pyramid"), "");
                EXPECT_TRUE(rebuild) << "the method changes the passes";
                break;
            case 2: EXPECT_FALSE(nodes.setParam("lighting.strength=" + std::to_string(0.5 + frame % 3), "")); break;
            default:  // a scene swap: the GBuffer reads the scene every frame
                inputs.scene = inputs.scene == &gpuA ? &gpuB : &gpuA;
                break;
        }
        if (rebuild) nodes.build(graph, context(), compiler(), inputs);
        loop.renderFrame(graph);
    }
    loop.finish();
    const auto last = readImage(context(), graph.image("tonemap.color"), graph.finalLayout("tonemap.color"));

    RenderGraph fresh(context());
    fresh.setOutputExtent(extent);
    nodes.build(fresh, context(), compiler(), inputs);
    fresh.compile();
    fresh.executeAndWait();
    EXPECT_EQ(readImage(context(), fresh.image("tonemap.color"), fresh.finalLayout("tonemap.color")), last);
}

}  // namespace
}  // namespace lw
