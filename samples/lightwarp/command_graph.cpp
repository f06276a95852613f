// `lightwarp graph`: the node types, a graph as JSON, or its compiled render graph as DOT.
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "default_graph.hpp"
#include "lightwarp/atomic_file.hpp"
#include "lightwarp/context.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/shader.hpp"
#include "options.hpp"
#include "validation_gate.hpp"

namespace lw::cli {
namespace {

std::string compact(double value) {
    std::ostringstream text;
    text << value;
    return text.str();
}

void printNodeTypes() {
    for (const NodeTypeInfo* info : NodeRegistry::instance().types()) {
        std::printf("%s: %s\n", info->type.c_str(), info->description.c_str());
        for (const SlotInfo& slot : info->inputs)
            std::printf("  in  %-16s %s%s\n", slot.name.c_str(), slot.description.c_str(), slot.optional ? " (optional)" : "");
        for (const SlotInfo& slot : info->outputs) std::printf("  out %-16s %s\n", slot.name.c_str(), slot.description.c_str());
        for (const ParamInfo& param : info->params) {
            std::string range;
            if (param.min || param.max)
                range = " [" + (param.min ? compact(*param.min) : "") + ", " + (param.max ? compact(*param.max) : "") + "]";
            for (const std::string& choice : param.choices) range += (range.empty() ? " " : "|") + choice;
            std::printf("  param %-14s %s = %s%s: %s\n", param.name.c_str(), paramTypeName(param.type),
                        param.defaultValue.dump().c_str(), range.c_str(), param.description.c_str());
        }
    }
}

}  // namespace

int runGraph(const Arguments& args) {
    OptionReader options("graph", args, {"--graph", "--save", "--set", "--output", "--width", "--height", "--device"},
                         {"--help", "--dot", "--json", "--nodes", "--validation"});
    if (options.flag("--help")) {
        std::puts(
            "usage: lightwarp graph [--graph FILE.json] [--set node.param=value]... [--output node.slot]...\n"
            "                       [--json | --dot [--width W --height H] [--validation] | --nodes | --save FILE.json]\n"
            "  --json   the graph file (default: the built-in lightwarp graph)\n"
            "  --dot    the compiled render graph in Graphviz DOT: passes, resources, accesses, culled passes\n"
            "  --nodes  every registered node type with its slots and parameters\n"
            "  --save   write the graph file");
        return 0;
    }
    if (options.flag("--nodes")) {
        printNodeTypes();
        return 0;
    }
    // Declared before the nodes so that it outlives them: built nodes own pipelines and samplers,
    // which must die before the device.
    std::optional<Context> context;
    NodeGraph nodes = options.value("--graph") ? NodeGraph::load(*options.value("--graph")) : defaultGraph();
    for (const std::string& assignment : options.values("--set")) nodes.setParam(assignment, "");
    for (const std::string& output : options.values("--output")) nodes.addOutput(output);
    nodes.validate(options.value("--graph", "built-in graph"));
    if (const auto file = options.value("--save")) {
        nodes.save(*file);
        return 0;
    }
    if (!options.flag("--dot")) {
        std::cout << nodes.toJson().dump(2) << '\n';
        return 0;
    }
    context.emplace(gatedContextOptions(options.value("--device", ""), options.flag("--validation")));
    ShaderCompiler compiler = ShaderCompiler::fromEnvironment();
    RenderGraph graph(*context);
    graph.setOutputExtent({options.positiveInt("--width", 800), options.positiveInt("--height", 600)});
    FrameInputs inputs;
    nodes.build(graph, *context, compiler, inputs);
    graph.compile();
    std::cout << graph.toDot();
    return 0;
}

}  // namespace lw::cli
