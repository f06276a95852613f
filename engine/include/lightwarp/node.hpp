#pragma once
// Pluggable graph nodes. A node type describes itself once (slots, parameters with
// type, default, range and a one-line description); that reflection drives the JSON
// graph format, `--set node.param=value`, the DOT export and the viewer's UI.
//
// Writing a node (samples/custom_node/ has a complete one):
//   class MyNode : public lw::Node {
//   public:
//       static const lw::NodeTypeInfo& typeInfo();   // name, slots, parameters
//       void setup(lw::NodeSetup& setup) override;   // declare passes in the render graph
//   };
//   LW_REGISTER_NODE(MyNode)                          // in the .cpp; no engine change
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

namespace lw {

class Context;
class RenderGraph;
class ShaderCompiler;
struct FrameInputs;

enum class ParamType { Bool, Int, Float, Enum, Vec3, Json };
const char* paramTypeName(ParamType type);

struct ParamInfo {
    std::string name;
    ParamType type = ParamType::Float;
    nlohmann::json defaultValue;
    std::optional<double> min, max;    // Int and Float
    std::vector<std::string> choices;  // Enum
    std::string description;
    // Changing it changes the passes or resources: the graph recompiles. Others apply
    // on the next frame without recompiling.
    bool changesGraph = false;
};

enum class SlotKind { Image, Buffer };

struct SlotInfo {
    std::string name;
    SlotKind kind = SlotKind::Image;
    std::string description;
    bool optional = false;  // inputs only
};

struct NodeTypeInfo {
    std::string type;
    std::string description;
    std::vector<SlotInfo> inputs;
    std::vector<SlotInfo> outputs;
    std::vector<ParamInfo> params;

    const ParamInfo* param(const std::string& name) const;
    const SlotInfo* input(const std::string& name) const;
    const SlotInfo* output(const std::string& name) const;
};

// What a node's setup() sees: the render graph to declare passes in, and the names of
// the resources its slots are connected to.
class NodeSetup {
public:
    NodeSetup(RenderGraph& graph, const Context& context, ShaderCompiler& compiler, const FrameInputs& inputs,
              std::string nodeName, std::function<std::string(const std::string&)> inputResource);
    RenderGraph& graph() const { return graph_; }
    const Context& context() const { return context_; }
    ShaderCompiler& compiler() const { return compiler_; }
    // Scene, camera, environment: valid through execution, contents read each frame.
    const FrameInputs& frameInputs() const { return inputs_; }

    // Resource connected to an input slot ("" for an unconnected optional input).
    std::string input(const std::string& slot) const { return inputResource_(slot); }
    // Resource an output slot produces: "<node>.<slot>".
    std::string output(const std::string& slot) const { return nodeName_ + "." + slot; }
    // Name for one of the node's passes or internal resources: "<node>" or "<node>/<part>".
    std::string scoped(const std::string& part = "") const { return part.empty() ? nodeName_ : nodeName_ + "/" + part; }

private:
    RenderGraph& graph_;
    const Context& context_;
    ShaderCompiler& compiler_;
    const FrameInputs& inputs_;
    std::string nodeName_;
    std::function<std::string(const std::string&)> inputResource_;
};

class Node {
public:
    virtual ~Node() = default;
    virtual void setup(NodeSetup& setup) = 0;
    // Whether a change of this parameter, given the current values, changes the passes
    // or resources (the default is ParamInfo::changesGraph).
    virtual bool changesGraph(const ParamInfo& param) const { return param.changesGraph; }

    const std::string& name() const { return name_; }
    // "node 'NAME' (TYPE)": how errors name this node.
    std::string label() const;
    const NodeTypeInfo& typeInfo() const { return *info_; }

    // Parameter values, always complete (defaults filled) and valid.
    const nlohmann::json& params() const { return params_; }
    template <class T>
    T param(const std::string& name) const {
        return params_.at(name).get<T>();
    }
    // Validates type and range; throws lw::Error naming the node and the parameter.
    // Returns true when the change needs a graph recompile.
    bool setParam(const std::string& name, const nlohmann::json& value);
    // Parses text as the parameter's type ("0.5", "true", "glossy", "1,2,3", JSON).
    bool setParamFromText(const std::string& name, const std::string& text);
    // Index of an Enum parameter's value among its choices, resolved when it was set.
    uint32_t enumIndex(const std::string& name) const;

protected:
    // Called once a parameter has a new value (and for every default at creation): a node
    // derives what it needs from the value here (a parsed JSON, a table), once rather than
    // every frame. Throwing lw::Error rejects the value; the previous one stays.
    virtual void parameterSet(const ParamInfo& param) { (void)param; }

private:
    friend class NodeRegistry;
    void apply(const ParamInfo& param);
    std::unordered_map<std::string, uint32_t> enumIndices_;
    std::string name_;
    const NodeTypeInfo* info_ = nullptr;
    nlohmann::json params_ = nlohmann::json::object();
};

class NodeRegistry {
public:
    using Factory = std::function<std::unique_ptr<Node>()>;
    static NodeRegistry& instance();

    void add(const NodeTypeInfo& info, Factory factory);
    // Throws lw::Error listing the known types when `type` is unknown.
    std::unique_ptr<Node> create(const std::string& type, const std::string& name) const;
    const NodeTypeInfo* find(const std::string& type) const;
    std::vector<const NodeTypeInfo*> types() const;

private:
    struct Entry {
        const NodeTypeInfo* info;
        Factory factory;
    };
    std::vector<Entry> entries_;
};

template <class NodeClass>
struct NodeRegistrar {
    NodeRegistrar() {
        NodeRegistry::instance().add(NodeClass::typeInfo(), [] { return std::make_unique<NodeClass>(); });
    }
};

#define LW_REGISTER_NODE(NodeClass) [[maybe_unused]] static const ::lw::NodeRegistrar<NodeClass> lwNodeRegistrar##NodeClass;

}  // namespace lw
