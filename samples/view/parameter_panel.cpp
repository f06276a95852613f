#include "parameter_panel.hpp"

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cmath>
#include <map>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "lightwarp/node_graph.hpp"

namespace lw::view {
namespace {

void tooltip(const ParamInfo& info) {
    if (!ImGui::IsItemHovered()) return;
    std::string text = info.description;
    if (info.min || info.max) {
        char range[96];
        std::snprintf(range, sizeof range, "\nrange [%g, %g]", info.min.value_or(-INFINITY), info.max.value_or(INFINITY));
        text += range;
    }
    if (info.changesGraph) text += "\n(changing it rebuilds the render graph)";
    ImGui::SetTooltip("%s", text.c_str());
}

// A text field for `current`, multi-line or not: the text once the field loses focus after an
// edit (a half-typed value is never applied), nothing before.
std::optional<std::string> editedText(const ParamInfo& info, const char* label, const std::string& current, bool multiline) {
    static std::map<ImGuiID, std::string> drafts;
    const ImGuiID id = ImGui::GetID(label);
    const auto draft = drafts.find(id);
    std::string text = draft != drafts.end() ? draft->second : current;
    if (multiline)
        ImGui::InputTextMultiline(label, &text, ImVec2(0, ImGui::GetTextLineHeight() * 4));
    else
        ImGui::InputText(label, &text);
    tooltip(info);
    if (ImGui::IsItemActive()) {
        drafts[id] = text;
        return std::nullopt;
    }
    if (draft == drafts.end()) return std::nullopt;
    drafts.erase(draft);
    if (!ImGui::IsItemDeactivatedAfterEdit()) return std::nullopt;
    return text;
}

// A widget for one parameter; the new value when the user changed it.
std::optional<nlohmann::json> drawParameter(const ParamInfo& info, const nlohmann::json& value) {
    const char* label = info.name.c_str();
    switch (info.type) {
        case ParamType::Bool: {
            bool v = value.get<bool>();
            if (ImGui::Checkbox(label, &v)) return nlohmann::json(v);
            break;
        }
        case ParamType::Int: {
            int v = value.get<int>();
            const int low = info.min ? static_cast<int>(std::max<double>(*info.min, INT_MIN)) : INT_MIN;
            const int high = info.max ? static_cast<int>(std::min<double>(*info.max, INT_MAX)) : INT_MAX;
            const bool small = info.min && info.max && *info.max - *info.min <= 64;
            const bool changed = small ? ImGui::SliderInt(label, &v, low, high, "%d", ImGuiSliderFlags_AlwaysClamp)
                                       : ImGui::DragInt(label, &v, 1.0f, low, high, "%d", ImGuiSliderFlags_AlwaysClamp);
            if (changed) return nlohmann::json(std::clamp(v, low, high));
            break;
        }
        case ParamType::Float: {
            float v = value.get<float>();
            const float low = info.min ? static_cast<float>(*info.min) : -FLT_MAX;
            const float high = info.max ? static_cast<float>(*info.max) : FLT_MAX;
            const float speed =
                info.min && info.max ? static_cast<float>(*info.max - *info.min) / 500.0f : std::max(0.001f, std::abs(v) * 0.01f);
            if (ImGui::DragFloat(label, &v, speed, low, high, "%.4g", ImGuiSliderFlags_AlwaysClamp))
                return nlohmann::json(std::clamp(v, low, high));
            break;
        }
        case ParamType::Enum: {
            const std::string current = value.get<std::string>();
            std::optional<nlohmann::json> chosen;
            if (ImGui::BeginCombo(label, current.c_str())) {
                for (const std::string& choice : info.choices)
                    if (ImGui::Selectable(choice.c_str(), choice == current) && choice != current) chosen = choice;
                ImGui::EndCombo();
            }
            tooltip(info);
            return chosen;
        }
        case ParamType::Vec3: {
            float v[3] = {value[0].get<float>(), value[1].get<float>(), value[2].get<float>()};
            const float low = info.min ? static_cast<float>(*info.min) : -FLT_MAX;
            const float high = info.max ? static_cast<float>(*info.max) : FLT_MAX;
            if (ImGui::DragFloat3(label, v, 0.01f, low, high, "%.3g", ImGuiSliderFlags_AlwaysClamp))
                return nlohmann::json::array({v[0], v[1], v[2]});
            break;
        }
        case ParamType::Path: {
            const std::optional<std::string> text = editedText(info, label, value.get<std::string>(), false);
            return text ? std::optional<nlohmann::json>(*text) : std::nullopt;
        }
        case ParamType::Json: {
            // Not JSON: rejected by the node, with the parameter's name.
            const std::optional<std::string> text = editedText(info, label, value.dump(), true);
            if (!text) return std::nullopt;
            return nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
        }
    }
    tooltip(info);
    return std::nullopt;
}

}  // namespace

std::optional<ParameterEdit> drawParameterPanel(const NodeGraph& nodes) {
    std::optional<ParameterEdit> edit;
    for (const auto& node : nodes.nodes()) {
        const NodeTypeInfo& type = node->typeInfo();
        if (type.params.empty()) continue;
        const std::string header = node->name() + " (" + type.type + ")";
        if (!ImGui::CollapsingHeader(header.c_str())) continue;
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", type.description.c_str());
        ImGui::PushID(node->name().c_str());
        for (const ParamInfo& info : type.params)
            if (auto value = drawParameter(info, node->params().at(info.name)); value && !edit)
                edit = ParameterEdit{node->name(), info.name, std::move(*value)};
        ImGui::PopID();
    }
    return edit;
}

}  // namespace lw::view
