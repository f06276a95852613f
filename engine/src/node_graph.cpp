#include "lightwarp/node_graph.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "lightwarp/atomic_file.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {

namespace {
// Graph files carry "lightwarp_graph": "MAJOR.MINOR". A reader loads its own major version
// with any minor up to its own (a minor only adds optional keys); a newer minor may hold
// keys it does not know, and another major changed meaning: both fail naming the two
// versions. lightwarp 0.1 wrote the integer 1, read as "1.0".
struct GraphFormatVersion {
    int major = 0, minor = 0;
    std::string text() const { return std::to_string(major) + "." + std::to_string(minor); }
};
constexpr GraphFormatVersion kGraphFormatVersion{1, 0};

GraphFormatVersion parseGraphFormatVersion(const nlohmann::json& value, const std::string& source) {
    if (value.is_number_integer()) return {value.get<int>(), 0};
    GraphFormatVersion version;
    int consumed = 0;
    if (!value.is_string() ||
        std::sscanf(value.get_ref<const std::string&>().c_str(), "%3d.%3d%n", &version.major, &version.minor, &consumed) != 2 ||
        size_t(consumed) != value.get_ref<const std::string&>().size() || version.major < 0 || version.minor < 0)
        throw Error(source + ": 'lightwarp_graph' must be a version \"MAJOR.MINOR\", got " + value.dump());
    return version;
}

void requireReadable(const GraphFormatVersion& file, const std::string& source) {
    if (file.major == kGraphFormatVersion.major && file.minor <= kGraphFormatVersion.minor) return;
    throw Error(source + ": graph format " + file.text() + " is not readable by this lightwarp, which reads graph format " +
                std::to_string(kGraphFormatVersion.major) + ".0 to " + kGraphFormatVersion.text());
}
}  // namespace

SlotRef SlotRef::parse(const std::string& text, const std::string& context) {
    const size_t dot = text.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == text.size() || text.find('.', dot + 1) != std::string::npos)
        throw Error(context + ": '" + text + "' is not of the form node.slot");
    return {text.substr(0, dot), text.substr(dot + 1)};
}

Node& NodeGraph::addNode(const std::string& type, const std::string& name) {
    if (name.empty() || name.find_first_of("./ ") != std::string::npos)
        throw Error("node name '" + name + "' must be non-empty without '.', '/' or spaces");
    if (findNode(name)) throw Error("two nodes named '" + name + "'");
    nodes_.push_back(NodeRegistry::instance().create(type, name));
    return *nodes_.back();
}

void NodeGraph::connect(const std::string& from, const std::string& to) {
    connections_.push_back({SlotRef::parse(from, "connection"), SlotRef::parse(to, "connection")});
}

void NodeGraph::addOutput(const std::string& slot) { outputs_.push_back(SlotRef::parse(slot, "output")); }

Node* NodeGraph::findNode(const std::string& name) {
    for (auto& node : nodes_)
        if (node->name() == name) return node.get();
    return nullptr;
}

Node& NodeGraph::node(const std::string& name) {
    if (Node* found = findNode(name)) return *found;
    throw Error("no node named '" + name + "'");
}

const Node& NodeGraph::node(const std::string& name) const { return const_cast<NodeGraph*>(this)->node(name); }

bool NodeGraph::setParam(const std::string& nodeDotParam, const std::string& text) {
    const size_t equals = nodeDotParam.find('=');
    const std::string target = equals == std::string::npos ? nodeDotParam : nodeDotParam.substr(0, equals);
    const SlotRef ref = SlotRef::parse(target, "--set");
    if (equals != std::string::npos) return node(ref.node).setParamFromText(ref.slot, nodeDotParam.substr(equals + 1));
    return node(ref.node).setParamFromText(ref.slot, text);
}

std::vector<Node*> NodeGraph::validate(const std::string& source) const {
    std::map<std::string, Node*> byName;
    for (const auto& node : nodes_) byName[node->name()] = node.get();
    auto lookup = [&](const SlotRef& ref, bool isInput) -> const SlotInfo& {
        auto it = byName.find(ref.node);
        if (it == byName.end()) throw Error(source + ": unknown node '" + ref.node + "' in '" + ref.text() + "'");
        const NodeTypeInfo& info = it->second->typeInfo();
        const SlotInfo* slot = isInput ? info.input(ref.slot) : info.output(ref.slot);
        if (!slot) {
            std::string known;
            for (const SlotInfo& s : isInput ? info.inputs : info.outputs) known += (known.empty() ? "" : ", ") + s.name;
            throw Error(source + ": node '" + ref.node + "' (" + info.type + ") has no " + (isInput ? "input" : "output") +
                        " slot '" + ref.slot + "' (" + (isInput ? "inputs" : "outputs") + ": " +
                        (known.empty() ? "none" : known) + ")");
        }
        return *slot;
    };
    std::map<std::string, std::set<std::string>> dependsOn;  // node -> nodes feeding it
    std::set<std::string> connectedInputs;
    for (const Connection& c : connections_) {
        const SlotInfo& from = lookup(c.from, false);
        const SlotInfo& to = lookup(c.to, true);
        if (from.kind != to.kind)
            throw Error(source + ": '" + c.from.text() + "' is " + (from.kind == SlotKind::Image ? "an image" : "a buffer") +
                        " but '" + c.to.text() + "' takes " + (to.kind == SlotKind::Image ? "an image" : "a buffer"));
        if (!connectedInputs.insert(c.to.text()).second) throw Error(source + ": input '" + c.to.text() + "' is connected twice");
        dependsOn[c.to.node].insert(c.from.node);
    }
    for (const auto& node : nodes_)
        for (const SlotInfo& input : node->typeInfo().inputs)
            if (!input.optional && !connectedInputs.count(node->name() + "." + input.name))
                throw Error(source + ": input '" + node->name() + "." + input.name + "' is not connected");
    if (outputs_.empty()) throw Error(source + ": the graph has no outputs");
    for (const SlotRef& output : outputs_) lookup(output, false);

    // Depth-first topological order; a node met again while on the stack closes a cycle.
    std::vector<Node*> order;
    std::map<std::string, int> state;  // 1 visiting, 2 done
    std::vector<std::string> stack;
    std::function<void(const std::string&)> visit = [&](const std::string& name) {
        if (state[name] == 2) return;
        if (state[name] == 1) {
            std::string cycle;
            for (auto it = std::find(stack.begin(), stack.end(), name); it != stack.end(); ++it) cycle += *it + " -> ";
            throw Error(source + ": cycle between nodes: " + cycle + name);
        }
        state[name] = 1;
        stack.push_back(name);
        for (const std::string& from : dependsOn[name]) visit(from);
        stack.pop_back();
        state[name] = 2;
        order.push_back(byName.at(name));
    };
    for (const auto& node : nodes_) visit(node->name());
    return order;
}

void NodeGraph::build(RenderGraph& graph, const Context& context, ShaderCompiler& compiler, const FrameInputs& inputs) const {
    const std::vector<Node*> order = validate();
    graph.clear();
    for (Node* node : order) {
        auto inputResource = [this, node](const std::string& slot) -> std::string {
            if (!node->typeInfo().input(slot))
                throw Error("node '" + node->name() + "' asked for unknown input slot '" + slot + "'");
            for (const Connection& c : connections_)
                if (c.to.node == node->name() && c.to.slot == slot) return c.from.text();
            return "";
        };
        NodeSetup setup(graph, context, compiler, inputs, node->name(), inputResource);
        node->setup(setup);
    }
    for (const SlotRef& output : outputs_) graph.markOutput(output.text());
}

nlohmann::ordered_json NodeGraph::toJson() const {
    nlohmann::ordered_json document;
    document["lightwarp_graph"] = kGraphFormatVersion.text();
    document["nodes"] = nlohmann::ordered_json::array();
    for (const auto& node : nodes_) {
        nlohmann::ordered_json entry;
        entry["name"] = node->name();
        entry["type"] = node->typeInfo().type;
        nlohmann::ordered_json params = nlohmann::ordered_json::object();
        for (const ParamInfo& info : node->typeInfo().params) params[info.name] = node->params().at(info.name);
        entry["params"] = std::move(params);
        document["nodes"].push_back(std::move(entry));
    }
    document["connections"] = nlohmann::ordered_json::array();
    for (const Connection& c : connections_) document["connections"].push_back(c.from.text() + " -> " + c.to.text());
    document["outputs"] = nlohmann::ordered_json::array();
    for (const SlotRef& output : outputs_) document["outputs"].push_back(output.text());
    return document;
}

NodeGraph NodeGraph::fromJson(const nlohmann::json& document, const std::string& source) {
    if (!document.is_object()) throw Error(source + ": a graph file is a JSON object");
    if (document.contains("lightwarp_graph"))
        requireReadable(parseGraphFormatVersion(document["lightwarp_graph"], source), source);
    for (const auto& [key, value] : document.items())
        if (key != "lightwarp_graph" && key != "nodes" && key != "connections" && key != "outputs")
            throw Error(source + ": unknown key '" + key + "'");
    NodeGraph graph;
    if (!document.contains("nodes") || !document["nodes"].is_array()) throw Error(source + ": 'nodes' must be an array");
    for (const auto& entry : document["nodes"]) {
        if (!entry.is_object() || !entry.contains("name") || !entry["name"].is_string() || !entry.contains("type") ||
            !entry["type"].is_string())
            throw Error(source + ": every node needs a string 'name' and 'type'");
        const std::string name = entry["name"].get<std::string>();
        try {
            Node& node = graph.addNode(entry["type"].get<std::string>(), name);
            if (entry.contains("params")) {
                if (!entry["params"].is_object()) throw Error("node '" + name + "': 'params' must be an object");
                for (const auto& [param, value] : entry["params"].items()) node.setParam(param, value);
            }
        } catch (const Error& error) {
            throw Error(source + ": " + error.what());
        }
    }
    auto stringArray = [&](const char* key) {
        std::vector<std::string> items;
        if (!document.contains(key)) return items;
        if (!document[key].is_array()) throw Error(source + ": '" + key + "' must be an array of strings");
        for (const auto& item : document[key]) {
            if (!item.is_string()) throw Error(source + ": '" + key + "' must be an array of strings");
            items.push_back(item.get<std::string>());
        }
        return items;
    };
    for (const std::string& connection : stringArray("connections")) {
        const size_t arrow = connection.find("->");
        if (arrow == std::string::npos) throw Error(source + ": connection '" + connection + "' is not \"a.out -> b.in\"");
        auto trim = [](std::string text) {
            text.erase(0, text.find_first_not_of(' '));
            text.erase(text.find_last_not_of(' ') + 1);
            return text;
        };
        try {
            graph.connect(trim(connection.substr(0, arrow)), trim(connection.substr(arrow + 2)));
        } catch (const Error& error) {
            throw Error(source + ": " + error.what());
        }
    }
    for (const std::string& output : stringArray("outputs")) {
        try {
            graph.addOutput(output);
        } catch (const Error& error) {
            throw Error(source + ": " + error.what());
        }
    }
    graph.validate(source);
    return graph;
}

NodeGraph NodeGraph::parse(std::string_view text, const std::string& source) {
    if (text.size() > kMaxGraphFileBytes) throw Error(source + ": graph file larger than 16 MiB");
    // The parser itself is iterative, but dump() and comparisons of what it returns recurse.
    const nlohmann::json::parser_callback_t limitDepth = [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
        if (depth > kMaxGraphJsonDepth)
            throw Error(source + ": JSON nested deeper than " + std::to_string(kMaxGraphJsonDepth) + " levels");
        return true;
    };
    nlohmann::json document;
    try {
        document = nlohmann::json::parse(text, limitDepth);
    } catch (const nlohmann::json::exception& parseError) {
        // parse_error for bad syntax, out_of_range for a number beyond double ("1e400").
        std::string message = parseError.what();
        if (auto at = message.find("parse error"); at != std::string::npos) message = message.substr(at);
        throw Error(source + ": malformed JSON: " + message);
    }
    return fromJson(document, source);
}

NodeGraph NodeGraph::load(const std::filesystem::path& file) {
    std::error_code error;
    const uintmax_t size = std::filesystem::file_size(file, error);
    if (error) throw Error("cannot read graph " + file.string() + ": " + error.message());
    if (size > kMaxGraphFileBytes) throw Error(file.string() + ": graph file larger than 16 MiB");
    std::ifstream in(file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return parse(text.str(), file.string());
}

void NodeGraph::save(const std::filesystem::path& file) const {
    ensureParentDirectory(file);
    writeFileAtomically(file, toJson().dump(2) + "\n");
}

}  // namespace lw
