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
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

namespace lw {

class Context;
class RenderGraph;
class ShaderCompiler;
struct FrameInputs;

// Path: a file's name as a string (empty for none); the node that reads the file checks it.
enum class ParamType { Bool, Int, Float, Enum, Vec3, Json, Path };
const char* paramTypeName(ParamType type);

// What C++ type Node::param<T> reads a value as: bool for Bool, an integer type for Int, a
// floating-point type for Float, std::string for Enum and Path, anything else (an array, a JSON value)
// for Vec3; a Json parameter reads as any type its value converts to.
enum class ParamReadType { Bool, Integer, Floating, String, Other };
template <class T>
constexpr ParamReadType paramReadType() {
    if constexpr (std::is_same_v<T, bool>)
        return ParamReadType::Bool;
    else if constexpr (std::is_integral_v<T>)
        return ParamReadType::Integer;
    else if constexpr (std::is_floating_point_v<T>)
        return ParamReadType::Floating;
    else if constexpr (std::is_same_v<T, std::string>)
        return ParamReadType::String;
    else
        return ParamReadType::Other;
}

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

// How the tiles of a still rendered in tiles (docs/tiling.md) must be cut so that a node's
// outputs in a tile's core equal the whole image's: its reach, in output pixels, from where a
// tile is cut (an output pixel depends on inputs and on the image border that far), the cell
// that tile origins are multiples of, and a tile's smallest side.
struct TileFootprint {
    uint32_t radius = 0;
    uint32_t alignment = 1;
    uint32_t minimumSide = 1;
};

class Node {
public:
    virtual ~Node() = default;
    virtual void setup(NodeSetup& setup) = 0;
    // Whether a change of this parameter, given the current values, changes the passes
    // or resources (the default is ParamInfo::changesGraph).
    virtual bool changesGraph(const ParamInfo& param) const { return param.changesGraph; }
    // This node's TileFootprint for an image of width x height pixels; none (the default):
    // not known, so a graph with this node is not rendered in tiles.
    virtual std::optional<TileFootprint> tileFootprint(uint32_t width, uint32_t height) const {
        (void)width, (void)height;
        return std::nullopt;
    }

    const std::string& name() const { return name_; }
    // "node 'NAME' (TYPE)": how errors name this node.
    std::string label() const;
    const NodeTypeInfo& typeInfo() const { return *info_; }

    // Parameter values, always complete (defaults filled) and valid.
    const nlohmann::json& params() const { return params_; }
    // A parameter's value as T (paramReadType). An undeclared name, a T that does not fit the
    // declared type (an Int read as float, a Float as int, ...) or a Json value that does not
    // convert throws lw::Error naming the node and the parameter: a mistyped read fails at
    // once instead of converting silently.
    template <class T>
    T param(const std::string& name) const {
        const nlohmann::json& value = paramValue(name, paramReadType<T>());
        try {
            return value.get<T>();
        } catch (const nlohmann::json::exception& error) {
            throwUnconvertible(name, error.what());
        }
    }
    // Validates type and range; throws lw::Error naming the node and the parameter.
    // Returns true when the change needs a graph recompile.
    bool setParam(const std::string& name, const nlohmann::json& value);
    // Parses text as the parameter's type ("0.5", "true", "glossy", "1,2,3", JSON).
    bool setParamFromText(const std::string& name, const std::string& text);
    // Index of an Enum parameter's value among its choices, resolved when it was set. Throws
    // lw::Error naming the node and the parameter for an undeclared or non-Enum one.
    uint32_t enumIndex(const std::string& name) const;
    // Counts the parameter changes since creation: what a cached pass's state includes.
    uint64_t paramsVersion() const { return paramsVersion_; }
    // The state (PassBuilder::cacheWhileUnchanged) of a pass whose execute callback reads
    // nothing from outside the graph but this node's parameters.
    std::function<uint64_t()> parameterState() const {
        return [this] { return paramsVersion_; };
    }

protected:
    // Called once a parameter has a new value (and for every default at creation, once every
    // parameter has its default and enum index, so it may read any of them): a node derives
    // what it needs from the value here (a parsed JSON, a table), once rather than every
    // frame. Throwing lw::Error rejects the value; the previous one stays.
    virtual void parameterSet(const ParamInfo& param) { (void)param; }

private:
    friend class NodeRegistry;
    void apply(const ParamInfo& param);
    void resolveEnumIndex(const ParamInfo& param);
    // The declaration of `name`; throws lw::Error listing the node's parameters if none.
    const ParamInfo& declared(const std::string& name) const;
    // The value of `name` after checking that `as` fits its declared type.
    const nlohmann::json& paramValue(const std::string& name, ParamReadType as) const;
    [[noreturn]] void throwUnconvertible(const std::string& name, const std::string& reason) const;
    std::unordered_map<std::string, uint32_t> enumIndices_;
    std::string name_;
    const NodeTypeInfo* info_ = nullptr;
    nlohmann::json params_ = nlohmann::json::object();
    uint64_t paramsVersion_ = 0;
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
