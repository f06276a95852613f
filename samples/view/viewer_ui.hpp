#pragma once
// The viewer's Dear ImGui layer: the GLFW and Vulkan backends, the window's input handed to
// the viewer unless a panel takes it, and what each frame draws: the split view's divider,
// the status line, the help and the panel (views, graph file, parameters, GPU timings),
// docked at the window's left edge, beside the image.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include <vulkan/vulkan.h>
#include <nlohmann/json.hpp>

#include "lightwarp/profile_report.hpp"
#include "render_setup.hpp"

struct GLFWwindow;

namespace lw::view {

// What the window shows: the graph's final image, two techniques around a divider (unwarped |
// warped by default), the curvature picture, or any image slot of the graph.
enum class ViewMode { Final, Split, Curvature, Slot };

// The viewer's handlers of the window's input and of the panel's widgets. The UI calls them
// as the input arrives and as the widgets are used, so the rest of a frame's panel shows
// their effect.
class ViewerControls {
public:
    // Input the panels do not take (window coordinates).
    virtual void onMouseButton(int button, bool pressed, double x, double y) = 0;
    virtual void onCursor(double x, double y) = 0;
    virtual void onScroll(double dy) = 0;
    virtual void onKey(int key, int mods) = 0;
    virtual void onDrop(const std::filesystem::path& path) = 0;

    // The panel's actions; it reports the lw::Error of those that throw (setView, setSplit,
    // saveGraph, loadGraph, writeReport).
    virtual void setView(ViewMode mode, const std::string& slot = {}) = 0;
    // The split view with techniques `left` | `right` (names of cli::techniques()).
    virtual void setSplit(const std::string& left, const std::string& right) = 0;
    virtual void saveGraph(const std::filesystem::path& file) = 0;
    virtual void loadGraph(const std::filesystem::path& file) = 0;
    virtual void applyParameter(const std::string& node, const std::string& param, const nlohmann::json& value) = 0;
    virtual void writeReport() = 0;
    virtual void report(const std::string& line, bool error) = 0;

protected:
    ~ViewerControls() = default;
};

// What the panel shows of the viewer. The references are read as the panel draws, after the
// widgets above them acted (the parameters of a graph just loaded, the timings a wait collected).
struct ViewerState {
    const cli::RenderSetup& setup;
    ViewMode mode;
    const std::string& slot;  // ViewMode::Slot
    float dividerX;           // window coordinates
    // The split's sides: technique names, chosen in the panel while splitChoosable (the
    // built-in graph has every technique's nodes; a graph of the user's does not).
    const std::string& splitLeft;
    const std::string& splitRight;
    bool splitChoosable;
    std::span<const float> frameMs;
    const ProfileCapture& timings;
    const std::filesystem::path& graphFile;  // the graph file field, whenever emptied
    uint32_t& reportFrames;                  // edited in the panel
};

class ViewerUi {
public:
    // Installs the window's callbacks, handing input to `controls`, before starting the
    // backends: the GLFW backend calls the callbacks installed before it, then its own. The
    // Vulkan backend draws in `renderPass` and rotates its buffers over `framesInFlight`.
    ViewerUi(const Context& context, GLFWwindow* window, VkRenderPass renderPass, uint32_t framesInFlight,
             ViewerControls& controls, bool showPanels);
    ~ViewerUi();
    ViewerUi(const ViewerUi&) = delete;
    ViewerUi& operator=(const ViewerUi&) = delete;

    // Builds this frame's draw data: the overlay, and the panel while shown.
    void draw(const ViewerState& state);
    // Records the draw data of the last draw(), inside the UI render pass.
    void record(VkCommandBuffer cmd) const;

    // The docked panel's width in a window `windowWidth` wide (window coordinates): the image
    // takes the rest; 0 while the panels are hidden.
    float panelWidth(float windowWidth) const;

    void showStatus(const std::string& line, bool error);
    void toggleHelp() { showHelp_ = !showHelp_; }
    void togglePanels() { showPanels_ = !showPanels_; }
    bool panelsShown() const { return showPanels_; }

private:
    void start(VkRenderPass renderPass, uint32_t framesInFlight);
    void stop();
    void drawOverlay(const ViewerState& state);
    void drawPanel(const ViewerState& state);
    void drawSplitChoice(const ViewerState& state);
    void drawTimings(const ViewerState& state);

    const Context& context_;
    GLFWwindow* window_;
    ViewerControls& controls_;
    VkDescriptorPool descriptors_ = VK_NULL_HANDLE;
    bool glfwBackendStarted_ = false, vulkanBackendStarted_ = false;

    bool showPanels_;
    bool showHelp_ = false;
    std::string status_;
    bool statusIsError_ = false;
    std::string graphPath_;  // the panel's graph file field
};

}  // namespace lw::view
