#pragma once
// `lightwarp view`: the render graph of a RenderSetup presented in a GLFW window, with a
// Dear ImGui panel for its parameters, views, timings, and an orbit camera. docs/viewer.md.
// The viewer coordinates: the presenter shows the graph's images, the UI draws the panels
// and hands the input over, the orbit camera moves the camera; the graph changes are its own.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lightwarp/frame_loop.hpp"
#include "lightwarp/render_graph.hpp"
#include "orbit_camera.hpp"
#include "presenter.hpp"
#include "render_setup.hpp"
#include "view_script.hpp"
#include "viewer_ui.hpp"

struct GLFWwindow;

namespace lw::view {

struct ViewerOptions {
    uint64_t frames = 0;                              // stop after this many presented frames; 0: when closed
    std::optional<std::filesystem::path> screenshot;  // of the last frame
    std::vector<ScriptEvent> script;
    bool showUi = true;
    std::filesystem::path reportFile = "lightwarp_view_report.json";
    uint32_t reportFrames = 100;
    std::filesystem::path graphFile = "lightwarp_view_graph.json";
    std::filesystem::path screenshotStem = "lightwarp_view";  // the P key: STEM_N.png and STEM_N.exr
};

class Viewer : private ViewerControls {
public:
    Viewer(cli::RenderSetup& setup, GLFWwindow* window, ViewerOptions options);
    ~Viewer();
    Viewer(const Viewer&) = delete;
    Viewer& operator=(const Viewer&) = delete;

    // Until the window closes, Escape, the script's quit or the frame count.
    void run();
    // One line for the end of a run: frames, resolution, median frame times.
    std::string summary();

    // Input, from the GLFW callbacks and the script alike (window coordinates).
    void onMouseButton(int button, bool pressed, double x, double y) override;
    void onCursor(double x, double y) override;
    void onScroll(double dy) override;
    void onKey(int key, int mods) override;
    void onDrop(const std::filesystem::path& path) override;

private:
    void replayScript();
    void applyScriptEvent(const ScriptEvent& event);
    bool drawFrame();
    void resizeIfNeeded();
    std::vector<PresentedSlot> presentedSlots() const;
    // The image area: the framebuffer right of the docked panel, where the graph's images go.
    VkRect2D imageArea() const;
    // Its left edge in window coordinates: the panel's width.
    double imageLeft() const;
    void recordFrameTime();
    void writeLinearImage(const std::filesystem::path& file);
    // `auto` strengths (RenderSetup::autoStrengths: --set, the script, the panel) are chosen
    // for the view once the camera rests (chooseStrengths, trials of kStrengthTrialFrames
    // frames) and kept until the view, a parameter or the graph changes: never while the
    // camera moves, so the image does not flicker.
    void chooseAutoStrengthsAtRest();

    // Graph changes. Each keeps the last good graph running when it throws.
    void rebuild();
    void reloadNodes();
    void applyParameter(const std::string& node, const std::string& param, const nlohmann::json& value) override;
    void setView(ViewMode mode, const std::string& slot = {}) override;
    void setSplit(const std::string& left, const std::string& right) override;
    // setView and setSplit: the view and the split's sides change together or not at all.
    void showView(ViewMode mode, const std::string& slot, const cli::Technique* left, const cli::Technique* right);
    void loadGraph(const std::filesystem::path& file) override;
    void saveGraph(const std::filesystem::path& file) override;
    void writeReport() override;
    bool shadersChanged();
    void report(const std::string& line, bool error) override;

    // The image slots the view shows, in presenting order; and those it needs as graph outputs
    // (what it shows and the linear image the P key writes).
    std::vector<std::string> shownSlots() const;
    std::vector<std::string> viewSlots() const;
    void addViewOutputs();
    // The split shows any two techniques in the built-in graph (the viewer adds every
    // technique's nodes to it); a graph of the user's has unwarped_tonemap | its final image.
    bool splitChoosable() const { return !setup_.techniques.empty(); }
    std::string linearSlot() const;
    double dividerX() const;

    cli::RenderSetup& setup_;
    GLFWwindow* window_;
    ViewerOptions options_;
    FrameLoop loop_;
    Presenter presenter_;
    OrbitCamera camera_;
    std::unique_ptr<RenderGraph> graph_;

    std::vector<std::string> baseOutputs_;
    std::string finalSlot_;
    ViewMode mode_ = ViewMode::Final;
    std::string slot_;  // ViewMode::Slot
    // The split's sides (with the built-in graph).
    const cli::Technique* splitLeft_ = cli::parseTechniques("unwarped", "split").front();
    const cli::Technique* splitRight_ = cli::parseTechniques("warped", "split").front();
    float divider_ = 0.5f;

    bool quit_ = false;
    int dragButton_ = -1;
    bool draggingDivider_ = false;
    double cursorX_ = 0, cursorY_ = 0;
    uint64_t presented_ = 0;
    uint64_t scriptClock_ = 0;  // presented frames, except while the script awaits a reload
    size_t nextEvent_ = 0;
    std::optional<uint64_t> awaitingReloadAfter_;  // reload attempts when the wait began
    std::chrono::steady_clock::time_point awaitStart_{};
    uint64_t reloadAttempts_ = 0;
    std::optional<std::filesystem::path> pendingScreenshot_;
    uint32_t screenshotCount_ = 0;

    std::map<std::filesystem::path, std::filesystem::file_time_type> shaderTimes_;
    std::chrono::steady_clock::time_point lastShaderPoll_{};
    std::chrono::steady_clock::time_point lastPresent_{};
    std::vector<float> frameMs_;      // wall time between presents, the last few seconds
    std::vector<double> allFrameMs_;  // the whole run, for the summary
    std::vector<double> buildMs_;     // each graph build (declare + compile), in order
    struct ViewState {
        Camera camera;
        uint32_t width = 0, height = 0;
        bool operator==(const ViewState&) const = default;
    };
    std::optional<ViewState> previousFrameView_;
    std::optional<ViewState> strengthsView_;  // where the auto strengths were chosen; none: choose again
    bool strengthSearchShown_ = false;        // the status line announced the search, which runs next frame

    // Last: made once the presenter's render pass exists, and stopped (the device idle)
    // before the graph, the swapchain and the frame loop go.
    ViewerUi ui_;
};

}  // namespace lw::view
