#pragma once
// The parameter panel, generated from the node reflection (lw::ParamInfo): every parameter
// of every node of the graph, a widget per parameter type, bounded by the declared range,
// enums as combo boxes, the description as tooltip. No node has UI code of its own.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace lw {
class NodeGraph;
}

namespace lw::view {

struct ParameterEdit {
    std::string node, param;
    nlohmann::json value;
};

// Draws the widgets (inside the current ImGui window); returns the edit made this frame.
std::optional<ParameterEdit> drawParameterPanel(const NodeGraph& nodes);

}  // namespace lw::view
