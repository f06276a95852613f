#include "viewer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>

#include <GLFW/glfw3.h>

#include "default_graph.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/profile_report.hpp"
#include "lightwarp/readback.hpp"
#include "lightwarp/timing_stats.hpp"
#include "matched_strength.hpp"
#include "techniques.hpp"

namespace lw::view {
namespace {

namespace fs = std::filesystem;
using cli::DefaultSlots;

constexpr uint32_t kFramesInFlight = 2;
constexpr size_t kFrameHistory = 240;  // the frame-time graph: about the last 4 to 10 seconds
// Frames per trial render of an auto strength's search: `render --frames 4` chooses the same.
constexpr uint32_t kStrengthTrialFrames = 4;

std::string lowerExtension(const fs::path& path) {
    std::string extension = path.extension().string();
    for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return extension;
}

bool isShaderSource(const fs::path& path) {
    const std::string extension = lowerExtension(path);
    return extension == ".comp" || extension == ".vert" || extension == ".frag" || extension == ".glsl";
}

int keyFromName(const std::string& name, int& mods) {
    std::string key = name;
    mods = 0;
    if (key.rfind("ctrl+", 0) == 0) {
        mods = GLFW_MOD_CONTROL;
        key = key.substr(5);
    }
    for (char& c : key) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (key.size() == 1 && key[0] >= 'A' && key[0] <= 'Z') return GLFW_KEY_A + (key[0] - 'A');
    if (key.size() == 1 && key[0] >= '0' && key[0] <= '9') return GLFW_KEY_0 + (key[0] - '0');
    if (key.size() >= 2 && key[0] == 'F' && key.find_first_not_of("0123456789", 1) == std::string::npos) {
        const int number = std::stoi(key.substr(1));
        if (number >= 1 && number <= 12) return GLFW_KEY_F1 + number - 1;
    }
    if (key == "ESCAPE") return GLFW_KEY_ESCAPE;
    throw Error("unknown key '" + name + "' (a letter, a digit, F1..F12, ESCAPE, ctrl+LETTER)");
}

// The split's labels with a graph of the user's (its sides are no techniques).
const std::string kUnwarpedLabel = "unwarped", kFinalLabel = "final";

float parseFloat(const std::string& text, const std::string& what) {
    char* end = nullptr;
    const float value = std::strtof(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(value)) throw Error(what + " needs a number, got '" + text + "'");
    return value;
}

}  // namespace

Viewer::Viewer(cli::RenderSetup& setup, GLFWwindow* window, ViewerOptions options)
    : setup_(setup),
      window_(window),
      options_(std::move(options)),
      loop_(*setup.context, kFramesInFlight),
      presenter_(*setup.context, loop_),
      camera_(setup),
      ui_(*setup.context, window, presenter_.uiRenderPass(), kFramesInFlight, *this, options_.showUi) {
    for (const SlotRef& output : setup_.nodes.outputs()) baseOutputs_.push_back(output.text());
    finalSlot_ = baseOutputs_.front();
}

Viewer::~Viewer() { loop_.finish(); }

// --- the loop ---------------------------------------------------------------------------

void Viewer::run() {
    // The first build at the image area's size, with the camera framed for it.
    resizeIfNeeded();
    if (!graph_) rebuild();
    while (!quit_ && !glfwWindowShouldClose(window_)) {
        glfwPollEvents();
        replayScript();
        if (quit_ || (options_.frames > 0 && presented_ >= options_.frames)) break;
        if (options_.screenshot && presented_ + 1 == options_.frames) pendingScreenshot_ = *options_.screenshot;
        if (shadersChanged()) {
            ++reloadAttempts_;
            try {
                reloadNodes();
                report("shaders reloaded", false);
            } catch (const Error& error) {
                report(error.what(), true);
            }
        }
        // Minimized (a zero-size framebuffer): nothing to draw until it has a size again.
        if (!drawFrame() && !presenter_.usable()) glfwWaitEventsTimeout(0.1);
    }
    loop_.finish();
}

void Viewer::replayScript() {
    while (nextEvent_ < options_.script.size() && options_.script[nextEvent_].frame <= scriptClock_) {
        const ScriptEvent& event = options_.script[nextEvent_];
        if (event.command == "await-reload") {
            const auto now = std::chrono::steady_clock::now();
            if (!awaitingReloadAfter_) {
                awaitingReloadAfter_ = reloadAttempts_;
                awaitStart_ = now;
            }
            if (reloadAttempts_ == *awaitingReloadAfter_) {
                if (now - awaitStart_ > std::chrono::seconds(60))
                    throw Error("script line " + std::to_string(event.line) + ": no shader change within 60 s");
                return;
            }
            awaitingReloadAfter_.reset();
            ++nextEvent_;
            continue;
        }
        ++nextEvent_;
        try {
            applyScriptEvent(event);
        } catch (const Error& error) {
            throw Error("script line " + std::to_string(event.line) + ": " + error.what());
        }
    }
}

void Viewer::applyScriptEvent(const ScriptEvent& event) {
    const std::vector<std::string>& a = event.arguments;
    if (event.command == "drag") {
        const std::map<std::string, int> buttons = {
            {"left", GLFW_MOUSE_BUTTON_LEFT}, {"right", GLFW_MOUSE_BUTTON_RIGHT}, {"middle", GLFW_MOUSE_BUTTON_MIDDLE}};
        const auto button = buttons.find(a[0]);
        if (button == buttons.end()) throw Error("drag needs left, right or middle, got '" + a[0] + "'");
        const float x0 = parseFloat(a[1], "drag"), y0 = parseFloat(a[2], "drag");
        const float x1 = parseFloat(a[3], "drag"), y1 = parseFloat(a[4], "drag");
        onCursor(x0, y0);
        onMouseButton(button->second, true, x0, y0);
        constexpr int kSteps = 8;
        for (int step = 1; step <= kSteps; ++step) {
            const float t = float(step) / kSteps;
            onCursor(x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
        }
        onMouseButton(button->second, false, x1, y1);
    } else if (event.command == "scroll") {
        onScroll(parseFloat(a[0], "scroll"));
    } else if (event.command == "key") {
        int mods = 0;
        const int key = keyFromName(a[0], mods);
        onKey(key, mods);
    } else if (event.command == "set") {
        const size_t equals = a[0].find('=');
        const size_t dot = a[0].find('.');
        if (equals == std::string::npos || dot == std::string::npos || dot > equals)
            throw Error("set needs NODE.PARAM=VALUE, got '" + a[0] + "'");
        const std::string node = a[0].substr(0, dot), param = a[0].substr(dot + 1, equals - dot - 1);
        const std::string text = a[0].substr(equals + 1);
        if (Node* target = setup_.nodes.findNode(node); !target) throw Error("no node '" + node + "' in the graph");
        if (setup_.setParamOrAuto(node, param, text)) rebuild();
        strengthsView_.reset();
    } else if (event.command == "resize") {
        glfwSetWindowSize(window_, static_cast<int>(parseFloat(a[0], "resize")), static_cast<int>(parseFloat(a[1], "resize")));
    } else if (event.command == "view") {
        if (a[0] == "final")
            setView(ViewMode::Final);
        else if (a[0] == "split")
            setView(ViewMode::Split);
        else if (a[0] == "curvature")
            setView(ViewMode::Curvature);
        else
            setView(ViewMode::Slot, a[0]);
    } else if (event.command == "split") {
        if (a.empty())
            setView(ViewMode::Split);
        else
            setSplit(a[0], a[1]);
    } else if (event.command == "divider") {
        divider_ = std::clamp(parseFloat(a[0], "divider"), 0.0f, 1.0f);
    } else if (event.command == "screenshot") {
        pendingScreenshot_ = a[0];
    } else if (event.command == "drop") {
        onDrop(a[0]);
    } else if (event.command == "quit") {
        quit_ = true;
    }
}

void Viewer::resizeIfNeeded() {
    int width = 0, height = 0;
    glfwGetFramebufferSize(window_, &width, &height);
    presenter_.fitFramebuffer(width, height);
    if (!presenter_.usable()) return;
    // The graph renders at the image area's resolution (the window's, less the panel's strip,
    // so a resize or the U key changes it): a new size recompiles it (transient memory is
    // re-planned for the new extent).
    const VkExtent2D extent = imageArea().extent;
    if (extent.width != setup_.width || extent.height != setup_.height) {
        setup_.width = extent.width;
        setup_.height = extent.height;
        // A camera the user has not moved is framed again for the new aspect: the model stays
        // whole beside the panel.
        if (camera_.framed()) camera_.reset();
        rebuild();
    }
}

VkRect2D Viewer::imageArea() const {
    const VkExtent2D extent = presenter_.extent();
    int windowWidth = 0, windowHeight = 0;
    glfwGetWindowSize(window_, &windowWidth, &windowHeight);
    // Window coordinates to framebuffer pixels: they differ on high-DPI screens.
    const uint32_t left = std::min(extent.width, uint32_t(std::lround(imageLeft() * extent.width / std::max(1, windowWidth))));
    return {{int32_t(left), 0}, {extent.width - left, extent.height}};
}

double Viewer::imageLeft() const {
    int width = 0, height = 0;
    glfwGetWindowSize(window_, &width, &height);
    return ui_.panelWidth(float(width));
}

bool Viewer::drawFrame() {
    resizeIfNeeded();
    if (!presenter_.usable()) return false;
    chooseAutoStrengthsAtRest();

    ui_.draw({.setup = setup_,
              .mode = mode_,
              .slot = slot_,
              .dividerX = float(dividerX()),
              .splitLeft = splitChoosable() ? splitLeft_->name : kUnwarpedLabel,
              .splitRight = splitChoosable() ? splitRight_->name : kFinalLabel,
              .splitChoosable = splitChoosable(),
              .frameMs = frameMs_,
              .timings = loop_.profiler().capture(),
              .graphFile = options_.graphFile,
              .reportFrames = options_.reportFrames});
    const std::optional<Presenter::Target> target = presenter_.acquire();
    if (!target) return false;
    setup_.inputs.frameNumber = loop_.framesSubmitted();
    presenter_.present(
        *graph_, *target, presentedSlots(), imageArea(), [&](VkCommandBuffer cmd) { ui_.record(cmd); }, pendingScreenshot_);
    if (pendingScreenshot_) {
        report("wrote " + pendingScreenshot_->string(), false);
        pendingScreenshot_.reset();
    }
    recordFrameTime();
    if (!awaitingReloadAfter_) ++scriptClock_;
    // Bounded memory over a long session: the report needs only the last frames.
    ProfileCapture& timings = loop_.profiler().capture();
    if (timings.frames.size() > 4 * size_t(options_.reportFrames) + kFrameHistory)
        timings.frames.erase(timings.frames.begin(), timings.frames.end() - (options_.reportFrames + kFrameHistory));
    ++presented_;
    return true;
}

std::vector<PresentedSlot> Viewer::presentedSlots() const {
    const std::vector<std::string> shown = shownSlots();
    if (mode_ == ViewMode::Split) return {{shown[0], 0.0f, divider_}, {shown[1], divider_, 1.0f}};
    return {{shown[0], 0.0f, 1.0f}};
}

// The wall time since the last present, for the panel's graph and the summary.
void Viewer::recordFrameTime() {
    const auto now = std::chrono::steady_clock::now();
    if (presented_ > 0) {
        const float ms = std::chrono::duration<float, std::milli>(now - lastPresent_).count();
        frameMs_.push_back(ms);
        allFrameMs_.push_back(ms);
        if (frameMs_.size() > kFrameHistory) frameMs_.erase(frameMs_.begin());
    }
    lastPresent_ = now;
}

void Viewer::chooseAutoStrengthsAtRest() {
    const ViewState view{setup_.inputs.camera, setup_.width, setup_.height};
    const bool resting = previousFrameView_ == view;
    previousFrameView_ = view;
    if (setup_.autoStrengths.empty() || !resting || strengthsView_ == view) {
        strengthSearchShown_ = false;
        return;
    }
    // The search holds the window for a while (trial renders): one frame says so first.
    if (!strengthSearchShown_) {
        ui_.showStatus("choosing the auto strengths for this view...", false);
        strengthSearchShown_ = true;
        return;
    }
    strengthSearchShown_ = false;
    loop_.finish();  // the trials declare the nodes' passes into a graph of their own
    try {
        cli::GraphRunner trials(setup_);
        const std::optional<std::vector<cli::StrengthChoice>> choices =
            cli::chooseStrengths(trials, setup_, kStrengthTrialFrames, [&] { return glfwWindowShouldClose(window_) != 0; });
        if (choices) report(cli::choicesText(*choices), false);
    } catch (const Error& error) {
        setup_.autoStrengths.clear();  // not again every frame
        report(error.what(), true);
    }
    rebuild();  // the nodes again for the viewer's graph
    strengthsView_ = view;
}

void Viewer::writeLinearImage(const fs::path& file) {
    const std::string slot = linearSlot();
    if (slot.empty()) throw Error("the graph has no linear image before its final tone map");
    loop_.finish();
    const ImageRGBA32F image = readImageRGBA32F(*setup_.context, graph_->image(slot), graph_->finalLayout(slot));
    writeImage(file, image.width, image.height, 4, image.texels, ImageEncoding::Float32);
}

// --- graph changes ------------------------------------------------------------------------

std::string Viewer::linearSlot() const {
    const SlotRef final = SlotRef::parse(finalSlot_, "final slot");
    for (const Connection& connection : setup_.nodes.connections())
        if (connection.to.node == final.node && connection.to.slot == "color") return connection.from.text();
    return {};
}

std::vector<std::string> Viewer::shownSlots() const {
    switch (mode_) {
        case ViewMode::Final: return {finalSlot_};
        case ViewMode::Split:
            if (!splitChoosable()) return {DefaultSlots::unwarpedColor, finalSlot_};
            return {splitLeft_->display, splitRight_->display};
        case ViewMode::Curvature: return {DefaultSlots::curvaturePicture};
        case ViewMode::Slot: return {slot_};
    }
    return {};
}

std::vector<std::string> Viewer::viewSlots() const {
    std::vector<std::string> slots = shownSlots();
    if (const std::string linear = linearSlot(); !linear.empty()) slots.push_back(linear);
    return slots;
}

// The view's slots as graph outputs after the graph's own: neither culled nor aliased (the
// graph culls the nodes of the techniques not shown).
void Viewer::addViewOutputs() {
    NodeGraph& nodes = setup_.nodes;
    for (const std::string& slot : viewSlots()) {
        const auto& outputs = nodes.outputs();
        if (std::none_of(outputs.begin(), outputs.end(), [&](const SlotRef& output) { return output.text() == slot; }))
            nodes.addOutput(slot);
    }
}

void Viewer::rebuild() {
    // Nodes may replace state their passes use while being declared again.
    loop_.finish();
    NodeGraph& nodes = setup_.nodes;
    nodes.clearOutputs();
    for (const std::string& slot : baseOutputs_) nodes.addOutput(slot);
    addViewOutputs();
    const auto start = std::chrono::steady_clock::now();
    auto next = std::make_unique<RenderGraph>(*setup_.context);
    setup_.build(*next);
    next->compile();
    graph_ = std::move(next);
    strengthsView_.reset();  // a new graph (scene, map, parameter, size): choose again
    buildMs_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
}

void Viewer::reloadNodes() {
    // Fresh nodes compile their pipelines anew (nodes make them once); unchanged shaders
    // come from the SPIR-V cache. On an error the previous nodes and graph keep running.
    loop_.finish();
    NodeGraph fresh = NodeGraph::fromJson(setup_.nodes.toJson(), "the current graph");
    std::swap(fresh, setup_.nodes);
    try {
        rebuild();
    } catch (...) {
        std::swap(fresh, setup_.nodes);
        throw;
    }
}

void Viewer::loadGraph(const fs::path& file) {
    NodeGraph loaded = NodeGraph::load(file);
    if (loaded.outputs().empty()) throw Error(file.string() + ": the graph has no output");
    loop_.finish();
    std::swap(loaded, setup_.nodes);
    const std::vector<std::string> previousOutputs = baseOutputs_;
    const std::string previousFinal = finalSlot_;
    const ViewMode previousMode = mode_;
    baseOutputs_.clear();
    for (const SlotRef& output : setup_.nodes.outputs()) baseOutputs_.push_back(output.text());
    finalSlot_ = baseOutputs_.front();
    mode_ = ViewMode::Final;
    try {
        rebuild();
    } catch (...) {
        std::swap(loaded, setup_.nodes);
        baseOutputs_ = previousOutputs;
        finalSlot_ = previousFinal;
        mode_ = previousMode;
        throw;
    }
    setup_.lightingFollowers = false;  // a graph of the user's: its nodes are its own
    setup_.techniques.clear();         // and it may lack the techniques' nodes
    report("loaded " + file.string(), false);
}

void Viewer::saveGraph(const fs::path& file) {
    // The graph as loaded: its own outputs, not those the current view added.
    NodeGraph& nodes = setup_.nodes;
    nodes.clearOutputs();
    for (const std::string& slot : baseOutputs_) nodes.addOutput(slot);
    nodes.save(file);
    addViewOutputs();
    report("wrote " + file.string(), false);
}

void Viewer::applyParameter(const std::string& node, const std::string& param, const nlohmann::json& value) {
    try {
        if (setup_.setParamOrAuto(node, param, value)) rebuild();
        strengthsView_.reset();
    } catch (const Error& error) {
        report(error.what(), true);
    }
}

void Viewer::setView(ViewMode mode, const std::string& slot) { showView(mode, slot, splitLeft_, splitRight_); }

void Viewer::setSplit(const std::string& left, const std::string& right) {
    if (!splitChoosable())
        throw Error("split " + left + " " + right +
                    ": picking the split's techniques needs the built-in graph (with a graph of your own the split "
                    "shows unwarped_tonemap.color | its final image)");
    // Two different names of the registry, or the error names them.
    const std::vector<const cli::Technique*> sides = cli::parseTechniques(left + "," + right, "split");
    showView(ViewMode::Split, {}, sides[0], sides[1]);
}

void Viewer::showView(ViewMode mode, const std::string& slot, const cli::Technique* left, const cli::Technique* right) {
    const ViewMode previousMode = mode_;
    const std::string previousSlot = slot_;
    const cli::Technique *previousLeft = splitLeft_, *previousRight = splitRight_;
    const auto restore = [&] {
        mode_ = previousMode;
        slot_ = previousSlot;
        splitLeft_ = previousLeft;
        splitRight_ = previousRight;
    };
    mode_ = mode;
    slot_ = slot;
    splitLeft_ = left;
    splitRight_ = right;
    const std::vector<std::string> wanted = shownSlots();
    for (const std::string& shown : wanted) {
        const SlotRef ref = SlotRef::parse(shown, "view");
        const Node* node = setup_.nodes.findNode(ref.node);
        if (!node || !node->typeInfo().output(ref.slot) || node->typeInfo().output(ref.slot)->kind != SlotKind::Image) {
            restore();
            throw Error("this view needs the image slot " + shown + ", which the graph does not have");
        }
    }
    try {
        rebuild();
        for (const std::string& shown : wanted)
            if (!presenter_.canShow(graph_->image(shown).format()))
                throw Error(shown + " is " + formatName(graph_->image(shown).format()) + ", which the window cannot show");
    } catch (...) {
        restore();
        rebuild();
        throw;
    }
}

void Viewer::writeReport() {
    ProfileCapture capture = loop_.profiler().capture();
    if (capture.frames.size() > options_.reportFrames)
        capture.frames.erase(capture.frames.begin(), capture.frames.end() - options_.reportFrames);
    capture.width = setup_.width;
    capture.height = setup_.height;
    capture.cpuCompileMs = graph_->statistics().compileCpuMs;
    writeJsonAtomically(options_.reportFile, toJson(capture));
    report("wrote " + options_.reportFile.string() + " (" + std::to_string(capture.frames.size()) + " frames)", false);
}

bool Viewer::shadersChanged() {
    const auto now = std::chrono::steady_clock::now();
    if (now - lastShaderPoll_ < std::chrono::milliseconds(250)) return false;
    lastShaderPoll_ = now;
    std::map<fs::path, fs::file_time_type> times;
    for (const fs::path& folder : setup_.compiler->searchPaths()) {
        std::error_code error;
        for (fs::recursive_directory_iterator it(folder, error), end; !error && it != end; it.increment(error))
            if (it->is_regular_file(error) && isShaderSource(it->path())) times[it->path()] = it->last_write_time(error);
    }
    const bool first = shaderTimes_.empty();
    const bool changed = times != shaderTimes_;
    shaderTimes_ = std::move(times);
    return changed && !first;
}

void Viewer::report(const std::string& line, bool error) {
    ui_.showStatus(line, error);
    // The script runs are read by tests and people: every status line also goes to stderr.
    std::fprintf(stderr, "lightwarp view: %s\n", line.c_str());
}

// --- input ------------------------------------------------------------------------------------

double Viewer::dividerX() const {
    int width = 0, height = 0;
    glfwGetWindowSize(window_, &width, &height);
    const double left = imageLeft();
    return left + divider_ * (width - left);
}

void Viewer::onMouseButton(int button, bool pressed, double x, double y) {
    cursorX_ = x;
    cursorY_ = y;
    if (!pressed) {
        if (button == dragButton_) dragButton_ = -1;
        draggingDivider_ = false;
        return;
    }
    // Presses count in the image area only; the panel's strip is the panel's.
    if (x < imageLeft()) return;
    dragButton_ = button;
    draggingDivider_ = mode_ == ViewMode::Split && button == GLFW_MOUSE_BUTTON_LEFT && std::abs(x - dividerX()) < 6.0;
}

void Viewer::onCursor(double x, double y) {
    const float dx = float(x - cursorX_), dy = float(y - cursorY_);
    cursorX_ = x;
    cursorY_ = y;
    if (dragButton_ < 0) return;
    if (draggingDivider_) {
        int width = 0, height = 0;
        glfwGetWindowSize(window_, &width, &height);
        const double left = imageLeft();
        divider_ = std::clamp(float((x - left) / std::max(1.0, width - left)), 0.0f, 1.0f);
    } else {
        camera_.drag(dragButton_, dx, dy);
    }
}

void Viewer::onScroll(double dy) { camera_.scroll(dy); }

void Viewer::onKey(int key, int mods) {
    try {
        switch (key) {
            case GLFW_KEY_ESCAPE: quit_ = true; break;
            case GLFW_KEY_H:
            case GLFW_KEY_F1: ui_.toggleHelp(); break;
            case GLFW_KEY_F: camera_.reset(); break;
            case GLFW_KEY_V: setView(ViewMode::Final); break;
            case GLFW_KEY_S:
                if (mods & GLFW_MOD_CONTROL)
                    saveGraph(options_.graphFile);
                else
                    setView(mode_ == ViewMode::Split ? ViewMode::Final : ViewMode::Split);
                break;
            case GLFW_KEY_C: setView(mode_ == ViewMode::Curvature ? ViewMode::Final : ViewMode::Curvature); break;
            case GLFW_KEY_U: ui_.togglePanels(); break;
            case GLFW_KEY_R:
                reloadNodes();
                report("shaders reloaded", false);
                break;
            case GLFW_KEY_T: writeReport(); break;
            case GLFW_KEY_P: {
                const std::string stem = options_.screenshotStem.string() + "_" + std::to_string(screenshotCount_++);
                writeLinearImage(stem + ".exr");
                pendingScreenshot_ = stem + ".png";
                break;
            }
            default: break;
        }
    } catch (const Error& error) {
        report(error.what(), true);
    }
}

void Viewer::onDrop(const fs::path& path) {
    try {
        const std::string extension = lowerExtension(path);
        if (isModelFile(path)) {
            Scene model = loadModel(
                path.string(), [&](const LogMessage& note) { report(note.text, false); }, setup_.modelOptions);
            loop_.finish();
            setup_.setModel(std::move(model), path.filename().string());
            camera_.reset();  // setModel framed it; this marks the camera as framed
            rebuild();
        } else if (extension == ".json") {
            loadGraph(path);
        } else {
            auto environment = EnvironmentMap::load(*setup_.context, *setup_.compiler, path);
            loop_.finish();
            setup_.environment = std::move(environment);
            setup_.inputs.environment = setup_.environment.get();
            rebuild();
        }
        report("loaded " + path.string(), false);
    } catch (const Error& error) {
        report(error.what(), true);
    }
}

std::string Viewer::summary() {
    std::vector<double> gpu;
    for (const FrameTiming& frame : loop_.profiler().capture().frames) gpu.push_back(frame.frameGpuMs);
    char line[320];
    int length =
        std::snprintf(line, sizeof line, "%llu frames at %ux%u, UI %s: frame %.1f ms median (wall), GPU %.1f ms median",
                      static_cast<unsigned long long>(presented_), setup_.width, setup_.height, ui_.panelsShown() ? "on" : "off",
                      allFrameMs_.empty() ? 0.0 : summarize(allFrameMs_).median, gpu.empty() ? 0.0 : summarize(gpu).median);
    // The first build also makes the nodes' pipelines; later ones reuse them.
    if (!buildMs_.empty())
        length += std::snprintf(line + length, sizeof line - length, "; graph built in %.0f ms", buildMs_.front());
    if (buildMs_.size() > 1)
        std::snprintf(line + length, sizeof line - length, ", rebuilt %zu times in %.0f ms median", buildMs_.size() - 1,
                      summarize(std::span<const double>(buildMs_).subspan(1)).median);
    return line;
}

}  // namespace lw::view
