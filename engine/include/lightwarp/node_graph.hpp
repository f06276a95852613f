#pragma once
// A graph of nodes: instances with parameters, connections "a.out -> b.in" and outputs.
// Loads from and saves to JSON (docs/nodes.md, "Graph files"); build() turns it into render
// graph passes in dependency order.
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "lightwarp/node.hpp"

namespace lw {

// What a graph file may be (docs/limits.md), checked before and while parsing.
inline constexpr size_t kMaxGraphFileBytes = size_t(16) << 20;
inline constexpr int kMaxGraphJsonDepth = 64;

struct SlotRef {
    std::string node, slot;
    std::string text() const { return node + "." + slot; }
    static SlotRef parse(const std::string& text, const std::string& context);
};

struct Connection {
    SlotRef from, to;  // an output slot into an input slot
};

class NodeGraph {
public:
    Node& addNode(const std::string& type, const std::string& name);
    void connect(const std::string& from, const std::string& to);
    void addOutput(const std::string& slot);
    void clearOutputs() { outputs_.clear(); }

    Node& node(const std::string& name);
    const Node& node(const std::string& name) const;
    Node* findNode(const std::string& name);
    const std::vector<std::unique_ptr<Node>>& nodes() const { return nodes_; }
    const std::vector<Connection>& connections() const { return connections_; }
    const std::vector<SlotRef>& outputs() const { return outputs_; }

    // "node.param" = text; throws naming the node or parameter. Returns true when the
    // render graph must be rebuilt.
    bool setParam(const std::string& nodeDotParam, const std::string& text);

    // Checks slots exist, required inputs are connected, kinds match, no cycles;
    // returns the nodes in dependency order. Errors name `source` (the file).
    std::vector<Node*> validate(const std::string& source = "graph") const;
    // Declares every node's passes into `graph` (after graph.clear()) and marks the outputs.
    void build(RenderGraph& graph, const Context& context, ShaderCompiler& compiler, const FrameInputs& inputs) const;

    nlohmann::ordered_json toJson() const;
    static NodeGraph fromJson(const nlohmann::json& document, const std::string& source);
    // A graph file's text; errors name `source`. load() reads the file and calls it.
    static NodeGraph parse(std::string_view text, const std::string& source);
    static NodeGraph load(const std::filesystem::path& file);
    void save(const std::filesystem::path& file) const;

private:
    std::vector<std::unique_ptr<Node>> nodes_;
    std::vector<Connection> connections_;
    std::vector<SlotRef> outputs_;
};

}  // namespace lw
