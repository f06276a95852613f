#include "lightwarp/node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <utility>

#include "lightwarp/error.hpp"

namespace lw {

const char* paramTypeName(ParamType type) {
    switch (type) {
        case ParamType::Bool: return "bool";
        case ParamType::Int: return "int";
        case ParamType::Float: return "float";
        case ParamType::Enum: return "enum";
        case ParamType::Vec3: return "vec3";
        case ParamType::Json: return "json";
        case ParamType::Path: return "path";
    }
    return "?";
}

const ParamInfo* NodeTypeInfo::param(const std::string& name) const {
    for (const ParamInfo& p : params)
        if (p.name == name) return &p;
    return nullptr;
}

const SlotInfo* NodeTypeInfo::input(const std::string& name) const {
    for (const SlotInfo& s : inputs)
        if (s.name == name) return &s;
    return nullptr;
}

const SlotInfo* NodeTypeInfo::output(const std::string& name) const {
    for (const SlotInfo& s : outputs)
        if (s.name == name) return &s;
    return nullptr;
}

NodeSetup::NodeSetup(RenderGraph& graph, const Context& context, ShaderCompiler& compiler, const FrameInputs& inputs,
                     std::string nodeName, std::function<std::string(const std::string&)> inputResource)
    : graph_(graph),
      context_(context),
      compiler_(compiler),
      inputs_(inputs),
      nodeName_(std::move(nodeName)),
      inputResource_(std::move(inputResource)) {}

namespace {

std::string describe(const nlohmann::json& value) {
    // Text from the command line need not be UTF-8, which dump() would throw on.
    std::string text = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return text.size() > 40 ? text.substr(0, 37) + "..." : text;
}

// The value in canonical form, or an error message.
nlohmann::json checked(const ParamInfo& info, const nlohmann::json& value, std::string& error) {
    auto inRange = [&](double x) {
        if ((info.min && x < *info.min) || (info.max && x > *info.max)) {
            std::ostringstream range;
            range << "out of range [" << (info.min ? std::to_string(*info.min) : "-inf") << ", "
                  << (info.max ? std::to_string(*info.max) : "inf") << "]";
            error = range.str();
            return false;
        }
        return true;
    };
    switch (info.type) {
        case ParamType::Bool:
            if (value.is_boolean()) return value;
            break;
        case ParamType::Int:
            if (value.is_number_integer() ||
                (value.is_number_float() && std::floor(value.get<double>()) == value.get<double>())) {
                const double x = value.get<double>();
                // Nodes read ints as int32_t: a wider value would wrap (or, from a double, be UB).
                if (x < double(std::numeric_limits<int32_t>::min()) || x > double(std::numeric_limits<int32_t>::max())) {
                    error = "is outside the 32-bit integer range";
                    return {};
                }
                if (!inRange(x)) return {};
                return static_cast<int32_t>(x);
            }
            break;
        case ParamType::Float:
            if (value.is_number() && std::isfinite(value.get<double>())) {
                if (!inRange(value.get<double>())) return {};
                return value.get<double>();
            }
            break;
        case ParamType::Enum:
            if (value.is_string()) {
                if (std::find(info.choices.begin(), info.choices.end(), value.get<std::string>()) != info.choices.end())
                    return value;
                std::string choices;
                for (const auto& choice : info.choices) choices += (choices.empty() ? "" : "|") + choice;
                error = "is not one of " + choices;
                return {};
            }
            break;
        case ParamType::Vec3:
            if (value.is_array() && value.size() == 3 && std::all_of(value.begin(), value.end(), [](const nlohmann::json& v) {
                    return v.is_number() && std::isfinite(v.get<double>());
                }))
                return value;
            break;
        case ParamType::Json: return value;
        case ParamType::Path:
            if (value.is_string()) return value;
            break;
    }
    error = "must be " + std::string(info.type == ParamType::Vec3 ? "an array of 3 numbers" : paramTypeName(info.type));
    return {};
}

bool readsAs(ParamType type, ParamReadType as) {
    switch (type) {
        case ParamType::Bool: return as == ParamReadType::Bool;
        case ParamType::Int: return as == ParamReadType::Integer;
        case ParamType::Float: return as == ParamReadType::Floating;
        case ParamType::Enum:
        case ParamType::Path: return as == ParamReadType::String;
        case ParamType::Vec3: return as == ParamReadType::Other;
        case ParamType::Json: return true;
    }
    return false;
}

const char* readTypeName(ParamReadType as) {
    switch (as) {
        case ParamReadType::Bool: return "bool";
        case ParamReadType::Integer: return "an integer";
        case ParamReadType::Floating: return "a floating-point number";
        case ParamReadType::String: return "a string";
        case ParamReadType::Other: return "a non-scalar type";
    }
    return "?";
}

}  // namespace

std::string Node::label() const { return "node '" + name_ + "' (" + info_->type + ")"; }

const ParamInfo& Node::declared(const std::string& name) const {
    if (const ParamInfo* info = info_->param(name)) return *info;
    std::string known;
    for (const ParamInfo& p : info_->params) known += (known.empty() ? "" : ", ") + p.name;
    throw Error(label() + " has no parameter '" + name + "' (parameters: " + (known.empty() ? "none" : known) + ")");
}

bool Node::setParam(const std::string& name, const nlohmann::json& value) {
    const ParamInfo& info = declared(name);
    std::string error;
    nlohmann::json canonical = checked(info, value, error);
    if (!error.empty() || canonical.is_null())
        throw Error("node '" + name_ + "': parameter '" + name + "' = " + describe(value) + " " +
                    (error.empty() ? "has the wrong type" : error));
    if (params_.contains(name) && params_[name] == canonical) return false;
    const bool graphChangeBefore = changesGraph(info);
    nlohmann::json previous = std::exchange(params_[name], std::move(canonical));
    try {
        apply(info);
    } catch (const Error&) {
        params_[name] = std::move(previous);
        apply(info);
        throw;
    }
    ++paramsVersion_;
    return graphChangeBefore || changesGraph(info);
}

void Node::apply(const ParamInfo& info) {
    resolveEnumIndex(info);
    parameterSet(info);
}

void Node::resolveEnumIndex(const ParamInfo& info) {
    if (info.type == ParamType::Enum) {
        const std::string value = params_.at(info.name).get<std::string>();
        const auto found = std::find(info.choices.begin(), info.choices.end(), value);
        if (found == info.choices.end()) {
            std::string choices;
            for (const auto& choice : info.choices) choices += (choices.empty() ? "" : "|") + choice;
            throw Error("node '" + name_ + "': parameter '" + info.name + "' = \"" + value + "\" is not one of " + choices);
        }
        enumIndices_[info.name] = static_cast<uint32_t>(found - info.choices.begin());
    }
}

uint32_t Node::enumIndex(const std::string& name) const {
    const ParamInfo& info = declared(name);
    if (info.type != ParamType::Enum)
        throw Error(label() + ": parameter '" + name + "' is declared " + paramTypeName(info.type) + ", read as an enum index");
    return enumIndices_.at(name);
}

const nlohmann::json& Node::paramValue(const std::string& name, ParamReadType as) const {
    const ParamInfo& info = declared(name);
    if (!readsAs(info.type, as))
        throw Error(label() + ": parameter '" + name + "' is declared " + paramTypeName(info.type) + ", read as " +
                    readTypeName(as));
    return params_.at(name);
}

void Node::throwUnconvertible(const std::string& name, const std::string& reason) const {
    throw Error(label() + ": parameter '" + name + "' = " + describe(params_.at(name)) + " does not convert: " + reason);
}

bool Node::setParamFromText(const std::string& name, const std::string& text) {
    const ParamInfo* info = info_->param(name);
    if (!info) return setParam(name, nullptr);  // reports the unknown parameter
    nlohmann::json value;
    switch (info->type) {
        case ParamType::Enum:
        case ParamType::Path: value = text; break;
        case ParamType::Vec3: {
            value = nlohmann::json::array();
            std::stringstream stream(text);
            for (std::string part; std::getline(stream, part, ',');) {
                char* end = nullptr;
                const double x = std::strtod(part.c_str(), &end);
                if (part.empty() || *end != '\0') {
                    value = text;
                    break;
                }
                value.push_back(x);
            }
            break;
        }
        default:
            value = nlohmann::json::parse(text, nullptr, false);
            // Reported as the wrong type; a json parameter would take any string, so it says so here.
            if (value.is_discarded() && info->type == ParamType::Json)
                throw Error("node '" + name_ + "': parameter '" + name + "' = " + describe(text) + " is not valid JSON");
            if (value.is_discarded()) value = text;
    }
    return setParam(name, value);
}

NodeRegistry& NodeRegistry::instance() {
    static NodeRegistry registry;
    return registry;
}

void NodeRegistry::add(const NodeTypeInfo& info, Factory factory) {
    if (find(info.type)) throw Error("node type '" + info.type + "' registered twice");
    entries_.push_back({&info, std::move(factory)});
}

const NodeTypeInfo* NodeRegistry::find(const std::string& type) const {
    for (const Entry& entry : entries_)
        if (entry.info->type == type) return entry.info;
    return nullptr;
}

std::vector<const NodeTypeInfo*> NodeRegistry::types() const {
    std::vector<const NodeTypeInfo*> all;
    for (const Entry& entry : entries_) all.push_back(entry.info);
    std::sort(all.begin(), all.end(), [](auto* a, auto* b) { return a->type < b->type; });
    return all;
}

std::unique_ptr<Node> NodeRegistry::create(const std::string& type, const std::string& name) const {
    for (const Entry& entry : entries_) {
        if (entry.info->type != type) continue;
        std::unique_ptr<Node> node = entry.factory();
        node->name_ = name;
        node->info_ = entry.info;
        for (const ParamInfo& param : entry.info->params) node->params_[param.name] = param.defaultValue;
        // parameterSet may read any parameter: every value and enum index is in place before its first call.
        for (const ParamInfo& param : entry.info->params) node->resolveEnumIndex(param);
        for (const ParamInfo& param : entry.info->params) node->parameterSet(param);
        return node;
    }
    std::string known;
    for (const NodeTypeInfo* info : types()) known += (known.empty() ? "" : ", ") + info->type;
    throw Error("node '" + name + "': unknown node type '" + type + "' (known types: " + known + ")");
}

}  // namespace lw
