// `lightwarp view`: the interactive viewer (samples/view/viewer.hpp, docs/viewer.md).
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include "commands.hpp"
#include "lightwarp/error.hpp"
#include "render_setup.hpp"
#include "techniques.hpp"
#include "view_script.hpp"
#include "viewer.hpp"

namespace lw::cli {
namespace {

constexpr const char* kHelp =
    "usage: lightwarp view [options] [--validation] [--no-ui] [--frames N] [--screenshot FILE.png]\n"
    "                      [--script FILE] [--report FILE.json] [--report-frames N] [--save-graph FILE.json]\n"
    "  a window presenting the graph's image at the window's resolution (--width/--height: its\n"
    "  initial size; the image takes what the panel leaves), with a parameter panel, views (a split\n"
    "  between any two techniques of `render --techniques`) and GPU timings; H or F1 lists the shortcuts\n"
    "  --frames N        quit after N presented frames (default: when the window closes)\n"
    "  --screenshot FILE the last frame as presented (UI included) to a PNG; needs --frames\n"
    "  --script FILE     replay input events at given frames (docs/viewer.md)\n"
    "  --no-ui           start with the panels hidden (U toggles them)\n"
    "  --report FILE     where the 'write profile report' button writes (default lightwarp_view_report.json)\n"
    "  --report-frames N frames in that report (default 100)\n"
    "  --save-graph FILE where Ctrl+S saves the graph (default lightwarp_view_graph.json)\n"
    "  --matched         every technique's strength auto (--set NODE.PARAM=auto: one), chosen as `render`\n"
    "                    chooses it, with trials of 4 frames, once the camera rests (docs/viewer.md)\n"
    "  --target-contrast G   the local contrast gain an auto strength reaches (default 1.2)\n"
    "  --compensate-luminance  with auto strengths: the gain alone is sought, each side shown at the\n"
    "                    unwarped image's mean luminance (as `render`)\n"
    "  --validation      run under the Khronos validation layer; any message fails the run (exit 1)\n";

std::string glfwLastError;

// GLFW's global state, initialised for the viewer's lifetime.
struct GlfwSession {
    GlfwSession() {
        glfwSetErrorCallback([](int, const char* description) { glfwLastError = description ? description : "unknown"; });
        if (!glfwInit()) throw Error("cannot open the display: " + glfwLastError);
        if (!glfwVulkanSupported()) {
            glfwTerminate();
            throw Error("GLFW finds no Vulkan loader able to present to this display");
        }
    }
    ~GlfwSession() { glfwTerminate(); }
    GlfwSession(const GlfwSession&) = delete;
    GlfwSession& operator=(const GlfwSession&) = delete;
};

struct Window {
    GLFWwindow* handle = nullptr;
    Window(uint32_t width, uint32_t height) {
        glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
        handle = glfwCreateWindow(int(width), int(height), "lightwarp view", nullptr, nullptr);
        if (!handle) throw Error("cannot create a window: " + glfwLastError);
    }
    ~Window() { glfwDestroyWindow(handle); }
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;
};

// The built-in graph with every technique's nodes, as `--techniques ALL` adds them (before
// --set, so `--set cavity.ridge=2` reaches them), so the split can show any two; the graph
// culls those not shown. A graph of the user's (--graph) is left as it is.
OptionReader withEveryTechnique(const OptionReader& options, const Arguments& args, std::set<std::string> valueOptions,
                                const std::set<std::string>& flags) {
    if (options.value("--graph")) return options;
    std::string names;
    for (const Technique& technique : techniques()) names += std::string(names.empty() ? "" : ",") + technique.name;
    Arguments extended = args;
    extended.insert(extended.end(), {"--techniques", names});
    valueOptions.insert("--techniques");
    return OptionReader("view", extended, std::move(valueOptions), flags);
}

bool hasDisplay() {
    for (const char* name : {"DISPLAY", "WAYLAND_DISPLAY"})
        if (const char* value = std::getenv(name); value && *value) return true;
    return false;
}

}  // namespace

int runView(const Arguments& args) {
    std::set<std::string> valueOptions = sceneValueOptions();
    valueOptions.insert(
        {"--frames", "--screenshot", "--script", "--report", "--report-frames", "--save-graph", "--target-contrast"});
    std::set<std::string> flags = sceneFlags();
    flags.insert({"--help", "--validation", "--no-ui", "--matched", "--compensate-luminance"});
    OptionReader options("view", args, valueOptions, flags);
    if (options.flag("--help")) {
        std::printf("%s%s", kHelp, sceneOptionsHelp);
        return 0;
    }
    view::ViewerOptions viewerOptions;
    viewerOptions.frames = options.value("--frames") ? options.positiveInt("--frames", 1) : 0;
    if (const auto screenshot = options.value("--screenshot")) {
        if (!viewerOptions.frames) throw Error("--screenshot needs --frames N (the frame it captures)");
        const std::string extension = std::filesystem::path(*screenshot).extension().string();
        if (extension != ".png" && extension != ".jpg" && extension != ".jpeg")
            throw Error("--screenshot " + *screenshot + ": unsupported extension (use .png, .jpg)");
        viewerOptions.screenshot = *screenshot;
    }
    if (const auto script = options.value("--script")) viewerOptions.script = view::loadScript(*script);
    viewerOptions.showUi = !options.flag("--no-ui");
    viewerOptions.reportFile = options.value("--report", viewerOptions.reportFile.string());
    viewerOptions.reportFrames = options.positiveInt("--report-frames", viewerOptions.reportFrames);
    viewerOptions.graphFile = options.value("--save-graph", viewerOptions.graphFile.string());
    const bool validation = options.flag("--validation");
    if (!hasDisplay())
        throw Error("no display: neither DISPLAY nor WAYLAND_DISPLAY is set (run it in a desktop session, or under xvfb-run)");

    GlfwSession glfw;
    Window window(options.positiveInt("--width", 800), options.positiveInt("--height", 600));
    HostInputs host{.choosesAutoStrengths = true};  // at rest (Viewer::chooseAutoStrengthsAtRest)
    ContextOptions& presentation = host.context;
    uint32_t extensionCount = 0;
    const char** extensions = glfwGetRequiredInstanceExtensions(&extensionCount);
    if (!extensions) throw Error("GLFW reports no Vulkan surface extensions for this display: " + glfwLastError);
    presentation.instanceExtensions.assign(extensions, extensions + extensionCount);
    presentation.createSurface = [&](VkInstance instance) {
        VkSurfaceKHR surface = VK_NULL_HANDLE;
        check(glfwCreateWindowSurface(instance, window.handle, nullptr, &surface), "glfwCreateWindowSurface");
        return surface;
    };
    std::string summary;
    {
        RenderSetup setup =
            RenderSetup::fromOptions(withEveryTechnique(options, args, valueOptions, flags), validation, std::move(host));
        view::Viewer viewer(setup, window.handle, std::move(viewerOptions));
        viewer.run();
        summary = viewer.summary();
    }
    std::printf("%s\n", summary.c_str());
    return 0;
}

}  // namespace lw::cli
