#include "viewer_ui.hpp"

#include <algorithm>
#include <cmath>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>
#include <imgui_stdlib.h>

#include "lightwarp/error.hpp"
#include "parameter_panel.hpp"
#include "techniques.hpp"

namespace lw::view {
namespace {

constexpr const char* kHelpText =
    "mouse   left drag: orbit    right or middle drag: pan    wheel: zoom\n"
    "        split view: drag the divider; the panel picks its two techniques\n"
    "F       reset the camera framing        H, F1   this help\n"
    "V       final image    S  split (unwarped | warped unless picked)    C  curvature\n"
    "U       show or hide the panel          P       screenshot (PNG + EXR of the linear image)\n"
    "R       reload the shaders              Ctrl+S  save the graph JSON\n"
    "T       write the profile report of the last frames\n"
    "drop    a .gltf/.glb/.ply/.obj/.stl (model), .json (graph) or image (environment map) onto the window\n"
    "Esc     quit";

// The docked panel's width, at most this share of the window's: the image keeps the rest.
constexpr float kPanelWidth = 340.0f;
constexpr float kPanelShareOfWindow = 0.45f;

void checkImgui(VkResult result) { check(result, "Dear ImGui Vulkan backend"); }

ViewerControls& controlsOf(GLFWwindow* window) { return *static_cast<ViewerControls*>(glfwGetWindowUserPointer(window)); }

}  // namespace

ViewerUi::ViewerUi(const Context& context, GLFWwindow* window, VkRenderPass renderPass, uint32_t framesInFlight,
                   ViewerControls& controls, bool showPanels)
    : context_(context), window_(window), controls_(controls), showPanels_(showPanels) {
    glfwSetWindowUserPointer(window_, &controls_);
    glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int) {
        if (ImGui::GetIO().WantCaptureMouse && action == GLFW_PRESS) return;
        double x = 0, y = 0;
        glfwGetCursorPos(w, &x, &y);
        controlsOf(w).onMouseButton(button, action == GLFW_PRESS, x, y);
    });
    glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) { controlsOf(w).onCursor(x, y); });
    glfwSetScrollCallback(window_, [](GLFWwindow* w, double, double dy) {
        if (!ImGui::GetIO().WantCaptureMouse) controlsOf(w).onScroll(dy);
    });
    glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) {
        if (action == GLFW_PRESS && !ImGui::GetIO().WantCaptureKeyboard) controlsOf(w).onKey(key, mods);
    });
    glfwSetDropCallback(window_, [](GLFWwindow* w, int count, const char** paths) {
        if (count > 0) controlsOf(w).onDrop(paths[0]);
    });

    try {
        start(renderPass, framesInFlight);
    } catch (...) {
        stop();
        throw;
    }
}

ViewerUi::~ViewerUi() { stop(); }

void ViewerUi::start(VkRenderPass renderPass, uint32_t framesInFlight) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the working folder
    ImGui::StyleColorsDark();
    glfwBackendStarted_ = ImGui_ImplGlfw_InitForVulkan(window_, true);
    if (!glfwBackendStarted_) throw Error("the Dear ImGui GLFW backend did not start");
    VkDescriptorPoolSize poolSize{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4};
    VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    poolInfo.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    poolInfo.maxSets = 4;
    poolInfo.poolSizeCount = 1;
    poolInfo.pPoolSizes = &poolSize;
    check(vkCreateDescriptorPool(context_.device(), &poolInfo, nullptr, &descriptors_), "UI descriptor pool");
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = context_.instance();
    info.PhysicalDevice = context_.physicalDevice();
    info.Device = context_.device();
    info.QueueFamily = context_.queueFamily();
    info.Queue = context_.queue();
    info.DescriptorPool = descriptors_;
    // The backend rotates its vertex buffers over ImageCount frames: one per frame in flight.
    info.MinImageCount = framesInFlight;
    info.ImageCount = framesInFlight;
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = checkImgui;
    vulkanBackendStarted_ = ImGui_ImplVulkan_Init(&info, renderPass);
    if (!vulkanBackendStarted_) throw Error("the Dear ImGui Vulkan backend did not start");
    context_.submitAndWait([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
}

// Undoes what the constructor did, also when it stopped half-way.
void ViewerUi::stop() {
    vkDeviceWaitIdle(context_.device());
    if (vulkanBackendStarted_) ImGui_ImplVulkan_Shutdown();
    if (glfwBackendStarted_) ImGui_ImplGlfw_Shutdown();
    if (ImGui::GetCurrentContext()) ImGui::DestroyContext();
    if (descriptors_) vkDestroyDescriptorPool(context_.device(), descriptors_, nullptr);
    vulkanBackendStarted_ = glfwBackendStarted_ = false;
    descriptors_ = VK_NULL_HANDLE;
    glfwSetWindowUserPointer(window_, nullptr);
    glfwSetMouseButtonCallback(window_, nullptr);
    glfwSetCursorPosCallback(window_, nullptr);
    glfwSetScrollCallback(window_, nullptr);
    glfwSetKeyCallback(window_, nullptr);
    glfwSetDropCallback(window_, nullptr);
}

float ViewerUi::panelWidth(float windowWidth) const {
    return showPanels_ ? std::floor(std::min(kPanelWidth, windowWidth * kPanelShareOfWindow)) : 0.0f;
}

void ViewerUi::showStatus(const std::string& line, bool error) {
    status_ = line;
    statusIsError_ = error;
}

void ViewerUi::draw(const ViewerState& state) {
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    drawOverlay(state);
    if (showPanels_) drawPanel(state);
    ImGui::Render();
}

void ViewerUi::record(VkCommandBuffer cmd) const { ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd); }

// What stays with the panels hidden: the divider, the status line and the help.
void ViewerUi::drawOverlay(const ViewerState& state) {
    ImDrawList* overlay = ImGui::GetForegroundDrawList();
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    const float imageLeft = panelWidth(display.x);
    if (state.mode == ViewMode::Split) {
        const float x = state.dividerX;
        overlay->AddLine(ImVec2(x, 0), ImVec2(x, display.y), IM_COL32(255, 255, 255, 200), 2.0f);
        const float leftWidth = ImGui::CalcTextSize(state.splitLeft.c_str()).x;
        overlay->AddText(ImVec2(x - 10 - leftWidth, display.y - 24), IM_COL32_WHITE, state.splitLeft.c_str());
        overlay->AddText(ImVec2(x + 10, display.y - 24), IM_COL32_WHITE, state.splitRight.c_str());
    }
    if (!status_.empty())
        overlay->AddText(ImVec2(imageLeft + 10, display.y - 44),
                         statusIsError_ ? IM_COL32(255, 90, 90, 255) : IM_COL32(200, 255, 200, 255), status_.c_str());
    if (showHelp_) {
        ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
        ImGui::Begin("Help (H or F1)", &showHelp_, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse);
        ImGui::TextUnformatted(kHelpText);
        ImGui::End();
    }
}

void ViewerUi::drawPanel(const ViewerState& state) {
    const cli::RenderSetup& setup = state.setup;
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    // Docked: the whole height of the window's left strip, which the image leaves free.
    ImGui::SetNextWindowPos(ImVec2(0, 0), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(panelWidth(display.x), display.y), ImGuiCond_Always);
    ImGui::Begin("lightwarp", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    ImGui::Text("%s, %ux%u  (H: help)", std::filesystem::path(setup.modelName).filename().string().c_str(), setup.width,
                setup.height);
    const float lastMs = state.frameMs.empty() ? 0.0f : state.frameMs.back();
    ImGui::Text("frame %.1f ms (%.1f fps)", lastMs, lastMs > 0 ? 1000.0f / lastMs : 0.0f);

    int mode = static_cast<int>(state.mode);
    bool viewChanged = ImGui::RadioButton("final", &mode, 0);
    ImGui::SameLine();
    viewChanged |= ImGui::RadioButton("split", &mode, 1);
    ImGui::SameLine();
    viewChanged |= ImGui::RadioButton("curvature", &mode, 2);
    std::string chosenSlot;
    if (ImGui::BeginCombo("image", state.mode == ViewMode::Slot ? state.slot.c_str() : "(pick a graph image)")) {
        for (const auto& node : setup.nodes.nodes())
            for (const SlotInfo& output : node->typeInfo().outputs) {
                if (output.kind != SlotKind::Image) continue;
                const std::string slot = node->name() + "." + output.name;
                if (ImGui::Selectable(slot.c_str(), state.mode == ViewMode::Slot && slot == state.slot)) chosenSlot = slot;
                if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", output.description.c_str());
            }
        ImGui::EndCombo();
    }
    try {
        if (!chosenSlot.empty())
            controls_.setView(ViewMode::Slot, chosenSlot);
        else if (viewChanged)
            controls_.setView(static_cast<ViewMode>(mode));
    } catch (const Error& error) {
        controls_.report(error.what(), true);
    }
    if (state.mode == ViewMode::Split) drawSplitChoice(state);

    // The buttons do what their keys do.
    if (ImGui::Button("reset camera")) controls_.onKey(GLFW_KEY_F, 0);
    ImGui::SameLine();
    if (ImGui::Button("screenshot")) controls_.onKey(GLFW_KEY_P, 0);
    ImGui::SameLine();
    if (ImGui::Button("reload shaders")) controls_.onKey(GLFW_KEY_R, 0);
    // `auto` on the strengths of what is shown (the split's sides, else the warp), chosen once
    // the camera rests; a value typed into a strength ends it.
    if (ImGui::Button("match strengths (auto)")) {
        const std::vector<std::string> shown = state.mode == ViewMode::Split && state.splitChoosable
                                                   ? std::vector<std::string>{state.splitLeft, state.splitRight}
                                                   : std::vector<std::string>{"warped"};
        for (const cli::Technique& technique : cli::techniques())
            if (technique.strengthNode && std::find(shown.begin(), shown.end(), technique.name) != shown.end())
                for (const char* param : technique.strengthParams)
                    if (param) controls_.applyParameter(technique.strengthNode, param, "auto");
    }
    if (graphPath_.empty()) graphPath_ = state.graphFile.string();
    ImGui::InputText("graph file", &graphPath_);
    try {
        if (ImGui::Button("save graph")) controls_.saveGraph(graphPath_);
        ImGui::SameLine();
        if (ImGui::Button("load graph")) controls_.loadGraph(graphPath_);
    } catch (const Error& error) {
        controls_.report(error.what(), true);
    }

    if (ImGui::CollapsingHeader("parameters", ImGuiTreeNodeFlags_DefaultOpen))
        if (const auto edit = drawParameterPanel(setup.nodes)) controls_.applyParameter(edit->node, edit->param, edit->value);

    if (ImGui::CollapsingHeader("GPU timings", ImGuiTreeNodeFlags_DefaultOpen)) drawTimings(state);
    ImGui::End();
}

// The split's two techniques, one combo box a side; picking the other side's technique swaps
// the sides.
void ViewerUi::drawSplitChoice(const ViewerState& state) {
    if (!state.splitChoosable) {
        ImGui::TextWrapped("split: unwarped | final image (picking techniques needs the built-in graph)");
        return;
    }
    std::string left = state.splitLeft, right = state.splitRight;
    const auto choose = [](const char* label, std::string& side, std::string& other) {
        bool changed = false;
        if (!ImGui::BeginCombo(label, side.c_str())) return false;
        for (const cli::Technique& technique : cli::techniques()) {
            if (ImGui::Selectable(technique.name, side == technique.name) && side != technique.name) {
                if (other == technique.name) other = side;
                side = technique.name;
                changed = true;
            }
            if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", technique.summary);
        }
        ImGui::EndCombo();
        return changed;
    };
    bool changed = choose("left", left, right);
    changed |= choose("right", right, left);
    try {
        if (changed) controls_.setSplit(left, right);
    } catch (const Error& error) {
        controls_.report(error.what(), true);
    }
}

void ViewerUi::drawTimings(const ViewerState& state) {
    const ProfileCapture& timings = state.timings;
    if (!state.frameMs.empty())
        ImGui::PlotLines("frame ms", state.frameMs.data(), int(state.frameMs.size()), 0, nullptr, 0.0f, FLT_MAX, ImVec2(0, 50));
    if (!timings.frames.empty() && ImGui::BeginTable("passes", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_Borders)) {
        const FrameTiming& last = timings.frames.back();
        ImGui::TableSetupColumn("pass");
        ImGui::TableSetupColumn("GPU ms");
        ImGui::TableHeadersRow();
        for (size_t p = 0; p < timings.passNames.size() && p < last.passGpuMs.size(); ++p) {
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(timings.passNames[p].c_str());
            ImGui::TableNextColumn();
            ImGui::Text("%.2f", last.passGpuMs[p]);
        }
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted("frame");
        ImGui::TableNextColumn();
        ImGui::Text("%.2f", last.frameGpuMs);
        ImGui::EndTable();
    }
    int frames = int(state.reportFrames);
    if (ImGui::InputInt("report frames", &frames)) state.reportFrames = uint32_t(std::clamp(frames, 1, 10000));
    if (ImGui::Button("write profile report")) {
        try {
            controls_.writeReport();
        } catch (const Error& error) {
            controls_.report(error.what(), true);
        }
    }
}

}  // namespace lw::view
