#include "viewer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>
#include <imgui_stdlib.h>

#include "default_graph.hpp"
#include "lightwarp/barriers.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/profile_report.hpp"
#include "lightwarp/readback.hpp"
#include "lightwarp/timing_stats.hpp"
#include "parameter_panel.hpp"

namespace lw::view {
namespace {

namespace fs = std::filesystem;
using cli::DefaultSlots;

constexpr uint32_t kFramesInFlight = 2;
constexpr size_t kFrameHistory = 240;  // the frame-time graph: about the last 4 to 10 seconds

constexpr const char* kHelpText =
    "mouse   left drag: orbit    right or middle drag: pan    wheel: zoom\n"
    "        split view: drag the divider\n"
    "F       reset the camera framing        H, F1   this help\n"
    "V       final image    S  unwarped | warped split    C  curvature\n"
    "U       show or hide the panels         P       screenshot (PNG + EXR of the linear image)\n"
    "R       reload the shaders              Ctrl+S  save the graph JSON\n"
    "T       write the profile report of the last frames\n"
    "drop    a .gltf/.glb (model), .json (graph) or image (environment map) onto the window\n"
    "Esc     quit";

void checkImgui(VkResult result) { check(result, "Dear ImGui Vulkan backend"); }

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

float parseFloat(const std::string& text, const std::string& what) {
    char* end = nullptr;
    const float value = std::strtof(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(value)) throw Error(what + " needs a number, got '" + text + "'");
    return value;
}

// The viewer's barriers are all on one-mip colour images.
VkImageMemoryBarrier2 colorBarrier(VkImage image, const ImageAccessState& from, const ImageAccessState& to) {
    return imageBarrier(image, VK_IMAGE_ASPECT_COLOR_BIT, from, to);
}

void barriers(VkCommandBuffer cmd, const std::vector<VkImageMemoryBarrier2>& images, const VkMemoryBarrier2* memory = nullptr) {
    pipelineBarrier(cmd, images.data(), uint32_t(images.size()), memory, memory ? 1 : 0);
}

// Images the window can show by a blit: colour formats the device blits from.
bool blittable(const Context& context, VkFormat format) {
    if (isDepthFormat(format)) return false;
    VkFormatProperties properties;
    vkGetPhysicalDeviceFormatProperties(context.physicalDevice(), format, &properties);
    return properties.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_SRC_BIT;
}

}  // namespace

// A read-back of the presented image, recorded into the frame that presents it.
struct Viewer::Capture {
    Buffer buffer;
    VkExtent2D extent;
};

Viewer::Viewer(cli::RenderSetup& setup, GLFWwindow* window, ViewerOptions options)
    : setup_(setup),
      window_(window),
      options_(std::move(options)),
      loop_(*setup.context, kFramesInFlight),
      swapchain_(*setup.context, kFramesInFlight) {
    for (const SlotRef& output : setup_.nodes.outputs()) baseOutputs_.push_back(output.text());
    finalSlot_ = baseOutputs_.front();

    // Ours first: the ImGui backend calls the callbacks installed before it, then its own.
    glfwSetWindowUserPointer(window_, this);
    glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int) {
        if (ImGui::GetIO().WantCaptureMouse && action == GLFW_PRESS) return;
        double x = 0, y = 0;
        glfwGetCursorPos(w, &x, &y);
        static_cast<Viewer*>(glfwGetWindowUserPointer(w))->onMouseButton(button, action == GLFW_PRESS, x, y);
    });
    glfwSetCursorPosCallback(
        window_, [](GLFWwindow* w, double x, double y) { static_cast<Viewer*>(glfwGetWindowUserPointer(w))->onCursor(x, y); });
    glfwSetScrollCallback(window_, [](GLFWwindow* w, double, double dy) {
        if (!ImGui::GetIO().WantCaptureMouse) static_cast<Viewer*>(glfwGetWindowUserPointer(w))->onScroll(dy);
    });
    glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) {
        if (action == GLFW_PRESS && !ImGui::GetIO().WantCaptureKeyboard)
            static_cast<Viewer*>(glfwGetWindowUserPointer(w))->onKey(key, mods);
    });
    glfwSetDropCallback(window_, [](GLFWwindow* w, int count, const char** paths) {
        if (count > 0) static_cast<Viewer*>(glfwGetWindowUserPointer(w))->onDrop(paths[0]);
    });

    try {
        startUi();
    } catch (...) {
        stopUi();
        throw;
    }
}

Viewer::~Viewer() {
    loop_.finish();
    stopUi();
}

void Viewer::startUi() {
    const Context& context = *setup_.context;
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
    check(vkCreateDescriptorPool(context.device(), &poolInfo, nullptr, &uiDescriptors_), "UI descriptor pool");
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = context.instance();
    info.PhysicalDevice = context.physicalDevice();
    info.Device = context.device();
    info.QueueFamily = context.queueFamily();
    info.Queue = context.queue();
    info.DescriptorPool = uiDescriptors_;
    // The backend rotates its vertex buffers over ImageCount frames: one per frame in flight.
    info.MinImageCount = kFramesInFlight;
    info.ImageCount = kFramesInFlight;
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = checkImgui;
    vulkanBackendStarted_ = ImGui_ImplVulkan_Init(&info, swapchain_.uiRenderPass());
    if (!vulkanBackendStarted_) throw Error("the Dear ImGui Vulkan backend did not start");
    context.submitAndWait([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
}

// Undoes what startUi() did, also when it stopped half-way.
void Viewer::stopUi() {
    vkDeviceWaitIdle(setup_.context->device());
    if (vulkanBackendStarted_) ImGui_ImplVulkan_Shutdown();
    if (glfwBackendStarted_) ImGui_ImplGlfw_Shutdown();
    if (ImGui::GetCurrentContext()) ImGui::DestroyContext();
    if (uiDescriptors_) vkDestroyDescriptorPool(setup_.context->device(), uiDescriptors_, nullptr);
    vulkanBackendStarted_ = glfwBackendStarted_ = false;
    uiDescriptors_ = VK_NULL_HANDLE;
    glfwSetWindowUserPointer(window_, nullptr);
    glfwSetMouseButtonCallback(window_, nullptr);
    glfwSetCursorPosCallback(window_, nullptr);
    glfwSetScrollCallback(window_, nullptr);
    glfwSetKeyCallback(window_, nullptr);
    glfwSetDropCallback(window_, nullptr);
}

// --- the loop ---------------------------------------------------------------------------

void Viewer::run() {
    rebuild();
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
        if (!drawFrame() && !swapchain_.usable()) glfwWaitEventsTimeout(0.1);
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
        if (setup_.setParamFromText(node, param, text)) rebuild();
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
    const VkExtent2D current = swapchain_.extent();
    if (!swapchainStale_ && uint32_t(width) == current.width && uint32_t(height) == current.height) return;
    loop_.finish();
    swapchainStale_ = false;
    if (!swapchain_.recreate(uint32_t(std::max(width, 0)), uint32_t(std::max(height, 0)))) return;
    // The graph renders at the window's resolution: a new size recompiles it (transient
    // memory is re-planned for the new extent).
    const VkExtent2D extent = swapchain_.extent();
    if (extent.width != setup_.width || extent.height != setup_.height) {
        setup_.width = extent.width;
        setup_.height = extent.height;
        rebuild();
    }
}

bool Viewer::drawFrame() {
    resizeIfNeeded();
    if (!swapchain_.usable()) return false;

    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    buildUi();
    ImGui::Render();

    const uint32_t slot = loop_.waitForNextSlot();
    const std::optional<uint32_t> image = swapchain_.acquire(slot);
    if (!image) {
        swapchainStale_ = true;
        return false;
    }
    if (pendingScreenshot_) {
        const VkExtent2D extent = swapchain_.extent();
        capture_ = std::make_unique<Capture>(Capture{Buffer(*setup_.context,
                                                            {VkDeviceSize(extent.width) * extent.height * 4,
                                                             VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryLocation::HostVisible},
                                                            "viewer screenshot"),
                                                     extent});
    }
    setup_.inputs.frameNumber = loop_.framesSubmitted();
    FramePresentation presentation;
    presentation.recordAfterGraph = [&](VkCommandBuffer cmd) { recordPresentation(cmd, *image); };
    presentation.wait = swapchain_.acquired(slot);
    presentation.waitStages = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
    presentation.signal = swapchain_.renderDone(*image);
    loop_.renderFrame(*graph_, presentation);
    if (!swapchain_.present(*image)) swapchainStale_ = true;

    if (capture_) {
        loop_.finish();
        writeScreenshot(*pendingScreenshot_);
        capture_.reset();
        pendingScreenshot_.reset();
    }
    const auto now = std::chrono::steady_clock::now();
    if (presented_ > 0) {
        const float ms = std::chrono::duration<float, std::milli>(now - lastPresent_).count();
        frameMs_.push_back(ms);
        allFrameMs_.push_back(ms);
        if (frameMs_.size() > kFrameHistory) frameMs_.erase(frameMs_.begin());
    }
    lastPresent_ = now;
    if (!awaitingReloadAfter_) ++scriptClock_;
    // Bounded memory over a long session: the report needs only the last frames.
    ProfileCapture& timings = loop_.profiler().capture();
    if (timings.frames.size() > 4 * size_t(options_.reportFrames) + kFrameHistory)
        timings.frames.erase(timings.frames.begin(), timings.frames.end() - (options_.reportFrames + kFrameHistory));
    ++presented_;
    return true;
}

void Viewer::recordPresentation(VkCommandBuffer cmd, uint32_t imageIndex) {
    const VkImage target = swapchain_.image(imageIndex);
    const VkExtent2D extent = swapchain_.extent();
    struct Source {
        std::string slot;
        float from, to;  // fractions of the width
    };
    std::vector<Source> sources;
    switch (mode_) {
        case ViewMode::Final: sources = {{finalSlot_, 0.0f, 1.0f}}; break;
        case ViewMode::Split: sources = {{DefaultSlots::unwarpedColor, 0.0f, divider_}, {finalSlot_, divider_, 1.0f}}; break;
        case ViewMode::Curvature: sources = {{DefaultSlots::curvaturePicture, 0.0f, 1.0f}}; break;
        case ViewMode::Slot: sources = {{slot_, 0.0f, 1.0f}}; break;
    }

    // The graph leaves its outputs readable by copies; a blit is another stage.
    std::vector<VkImageMemoryBarrier2> before;
    for (const Source& source : sources) {
        const VkImageLayout layout = graph_->finalLayout(source.slot);
        before.push_back(colorBarrier(graph_->image(source.slot).handle(),
                                      {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, layout},
                                      {VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_READ_BIT, layout}));
    }
    // Chained to the acquire semaphore's wait (all transfers).
    before.push_back(
        colorBarrier(target, {VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED},
                     {VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL}));
    barriers(cmd, before);
    for (const Source& source : sources) {
        const Image& image = graph_->image(source.slot);
        const int32_t srcFrom = int32_t(std::lround(source.from * image.width()));
        const int32_t srcTo = int32_t(std::lround(source.to * image.width()));
        const int32_t dstFrom = int32_t(std::lround(source.from * extent.width));
        const int32_t dstTo = int32_t(std::lround(source.to * extent.width));
        if (srcTo <= srcFrom || dstTo <= dstFrom) continue;
        VkImageBlit blit{};
        blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.srcOffsets[0] = {srcFrom, 0, 0};
        blit.srcOffsets[1] = {srcTo, int32_t(image.height()), 1};
        blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.dstOffsets[0] = {dstFrom, 0, 0};
        blit.dstOffsets[1] = {dstTo, int32_t(extent.height), 1};
        vkCmdBlitImage(cmd, image.handle(), graph_->finalLayout(source.slot), target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                       &blit, VK_FILTER_NEAREST);
    }
    // The graph's next frame synchronizes with copies of its outputs: chain the blits to them.
    std::vector<VkImageMemoryBarrier2> after;
    for (const Source& source : sources) {
        const VkImageLayout layout = graph_->finalLayout(source.slot);
        after.push_back(colorBarrier(graph_->image(source.slot).handle(),
                                     {VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_NONE, layout},
                                     {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, layout}));
    }
    after.push_back(
        colorBarrier(target, {VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL},
                     {VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                      VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                      VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}));
    barriers(cmd, after);

    VkRenderPassBeginInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    pass.renderPass = swapchain_.uiRenderPass();
    pass.framebuffer = swapchain_.framebuffer(imageIndex);
    pass.renderArea.extent = extent;
    vkCmdBeginRenderPass(cmd, &pass, VK_SUBPASS_CONTENTS_INLINE);
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
    vkCmdEndRenderPass(cmd);

    if (!capture_) return;
    // The render pass made its writes visible to transfers (swapchain.cpp).
    barriers(cmd,
             {colorBarrier(target, {VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR},
                           {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL})});
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {capture_->extent.width, capture_->extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, capture_->buffer.handle(), 1, &copy);
    VkMemoryBarrier2 toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    toHost.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    toHost.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    toHost.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
    toHost.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
    // Back for presenting; the frame's semaphore signal waits for the transition.
    barriers(cmd,
             {colorBarrier(target, {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL},
                           {VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR})},
             &toHost);
}

void Viewer::writeScreenshot(const fs::path& file) {
    const VkExtent2D extent = capture_->extent;
    const auto* bytes = static_cast<const uint8_t*>(capture_->buffer.mapped());
    std::vector<uint8_t> rgba(bytes, bytes + size_t(extent.width) * extent.height * 4);
    if (swapchain_.format() == VK_FORMAT_B8G8R8A8_UNORM)
        for (size_t i = 0; i < rgba.size(); i += 4) std::swap(rgba[i], rgba[i + 2]);
    writeImage(file, extent.width, extent.height, rgba);
    report("wrote " + file.string(), false);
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

std::vector<std::string> Viewer::viewSlots() const {
    std::vector<std::string> slots;
    switch (mode_) {
        case ViewMode::Final: break;
        case ViewMode::Split: slots.push_back(DefaultSlots::unwarpedColor); break;
        case ViewMode::Curvature: slots.push_back(DefaultSlots::curvaturePicture); break;
        case ViewMode::Slot: slots.push_back(slot_); break;
    }
    if (const std::string linear = linearSlot(); !linear.empty()) slots.push_back(linear);
    return slots;
}

void Viewer::rebuild() {
    // Nodes may replace state their passes use while being declared again.
    loop_.finish();
    NodeGraph& nodes = setup_.nodes;
    nodes.clearOutputs();
    for (const std::string& slot : baseOutputs_) nodes.addOutput(slot);
    for (const std::string& slot : viewSlots())
        if (std::find(baseOutputs_.begin(), baseOutputs_.end(), slot) == baseOutputs_.end()) nodes.addOutput(slot);
    const auto start = std::chrono::steady_clock::now();
    auto next = std::make_unique<RenderGraph>(*setup_.context);
    setup_.build(*next);
    next->compile();
    graph_ = std::move(next);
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
    setup_.unwarpedFollows = false;  // a graph of the user's: its nodes are its own
    report("loaded " + file.string(), false);
}

void Viewer::saveGraph(const fs::path& file) {
    // The graph as loaded: its own outputs, not those the current view added.
    NodeGraph& nodes = setup_.nodes;
    nodes.clearOutputs();
    for (const std::string& slot : baseOutputs_) nodes.addOutput(slot);
    nodes.save(file);
    for (const std::string& slot : viewSlots())
        if (std::find(baseOutputs_.begin(), baseOutputs_.end(), slot) == baseOutputs_.end()) nodes.addOutput(slot);
    report("wrote " + file.string(), false);
}

void Viewer::applyParameter(const std::string& node, const std::string& param, const nlohmann::json& value) {
    try {
        if (setup_.setParam(node, param, value)) rebuild();
    } catch (const Error& error) {
        report(error.what(), true);
    }
}

void Viewer::setView(ViewMode mode, const std::string& slot) {
    const std::string wanted = mode == ViewMode::Split       ? DefaultSlots::unwarpedColor
                               : mode == ViewMode::Curvature ? DefaultSlots::curvaturePicture
                               : mode == ViewMode::Slot      ? slot
                                                             : finalSlot_;
    const SlotRef ref = SlotRef::parse(wanted, "view");
    const Node* node = setup_.nodes.findNode(ref.node);
    if (!node || !node->typeInfo().output(ref.slot) || node->typeInfo().output(ref.slot)->kind != SlotKind::Image)
        throw Error("this view needs the image slot " + wanted + ", which the graph does not have");
    const ViewMode previousMode = mode_;
    const std::string previousSlot = slot_;
    mode_ = mode;
    slot_ = slot;
    try {
        rebuild();
        if (!blittable(*setup_.context, graph_->image(wanted).format()))
            throw Error(wanted + " is " + formatName(graph_->image(wanted).format()) + ", which the window cannot show");
    } catch (...) {
        mode_ = previousMode;
        slot_ = previousSlot;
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
    status_ = line;
    statusIsError_ = error;
    // The script runs are read by tests and people: every status line also goes to stderr.
    std::fprintf(stderr, "lightwarp view: %s\n", line.c_str());
}

// --- camera ---------------------------------------------------------------------------------

void Viewer::orbit(float dx, float dy) {
    Camera& camera = setup_.inputs.camera;
    const glm::vec3 offset = camera.eye - camera.target;
    const float radius = glm::length(offset);
    float yaw = std::atan2(offset.x, offset.z);
    float pitch = std::asin(std::clamp(offset.y / radius, -1.0f, 1.0f));
    yaw -= dx * 0.01f;
    pitch = std::clamp(pitch + dy * 0.01f, -1.55f, 1.55f);
    camera.eye =
        camera.target + radius * glm::vec3(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
}

void Viewer::pan(float dx, float dy) {
    Camera& camera = setup_.inputs.camera;
    const glm::vec3 forward = glm::normalize(camera.target - camera.eye);
    const glm::vec3 right = glm::normalize(glm::cross(forward, camera.up));
    const glm::vec3 up = glm::cross(right, forward);
    // One pixel moves the target by one pixel's footprint at the target's depth.
    const float height = camera.projection == Camera::Projection::Orthographic
                             ? camera.orthoHeight
                             : 2.0f * glm::length(camera.target - camera.eye) * std::tan(glm::radians(camera.fovYDegrees) / 2);
    const glm::vec3 shift = (-dx * right + dy * up) * (height / float(std::max(1u, setup_.height)));
    camera.eye += shift;
    camera.target += shift;
}

void Viewer::zoom(float factor) {
    Camera& camera = setup_.inputs.camera;
    if (camera.projection == Camera::Projection::Orthographic) {
        camera.orthoHeight *= factor;
        return;
    }
    // The depth range scales with the distance, so the model stays between the planes.
    camera.eye = camera.target + (camera.eye - camera.target) * factor;
    camera.nearPlane *= factor;
    camera.farPlane *= factor;
}

void Viewer::resetCamera() {
    setup_.inputs.camera = frameBounds(setup_.scene->bounds(), setup_.projection, float(setup_.width) / float(setup_.height));
    applyOverrides(setup_.inputs.camera, setup_.cameraOverrides);
}

double Viewer::dividerX() const {
    int width = 0, height = 0;
    glfwGetWindowSize(window_, &width, &height);
    return divider_ * width;
}

// --- input ------------------------------------------------------------------------------------

void Viewer::onMouseButton(int button, bool pressed, double x, double y) {
    cursorX_ = x;
    cursorY_ = y;
    if (!pressed) {
        if (button == dragButton_) dragButton_ = -1;
        draggingDivider_ = false;
        return;
    }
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
        divider_ = std::clamp(float(x / std::max(1, width)), 0.0f, 1.0f);
    } else if (dragButton_ == GLFW_MOUSE_BUTTON_LEFT) {
        orbit(dx, dy);
    } else {
        pan(dx, dy);
    }
}

void Viewer::onScroll(double dy) { zoom(std::pow(0.9f, float(dy))); }

void Viewer::onKey(int key, int mods) {
    try {
        switch (key) {
            case GLFW_KEY_ESCAPE: quit_ = true; break;
            case GLFW_KEY_H:
            case GLFW_KEY_F1: showHelp_ = !showHelp_; break;
            case GLFW_KEY_F: resetCamera(); break;
            case GLFW_KEY_V: setView(ViewMode::Final); break;
            case GLFW_KEY_S:
                if (mods & GLFW_MOD_CONTROL)
                    saveGraph(options_.graphFile);
                else
                    setView(mode_ == ViewMode::Split ? ViewMode::Final : ViewMode::Split);
                break;
            case GLFW_KEY_C: setView(mode_ == ViewMode::Curvature ? ViewMode::Final : ViewMode::Curvature); break;
            case GLFW_KEY_U: options_.showUi = !options_.showUi; break;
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
        if (extension == ".gltf" || extension == ".glb") {
            Scene model = loadModel(path.string(), [&](const LogMessage& note) { report(note.text, false); });
            loop_.finish();
            setup_.setModel(std::move(model), path.filename().string());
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

// --- UI -----------------------------------------------------------------------------------------

void Viewer::buildUi() {
    ImDrawList* overlay = ImGui::GetForegroundDrawList();
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    if (mode_ == ViewMode::Split) {
        const float x = float(dividerX());
        overlay->AddLine(ImVec2(x, 0), ImVec2(x, display.y), IM_COL32(255, 255, 255, 200), 2.0f);
        overlay->AddText(ImVec2(x - 80, display.y - 24), IM_COL32_WHITE, "unwarped");
        overlay->AddText(ImVec2(x + 10, display.y - 24), IM_COL32_WHITE, "warped");
    }
    if (!status_.empty())
        overlay->AddText(ImVec2(10, display.y - 44), statusIsError_ ? IM_COL32(255, 90, 90, 255) : IM_COL32(200, 255, 200, 255),
                         status_.c_str());
    if (showHelp_) {
        ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
        ImGui::Begin("Help (H or F1)", &showHelp_, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse);
        ImGui::TextUnformatted(kHelpText);
        ImGui::End();
    }
    if (!options_.showUi) return;

    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(std::min(380.0f, display.x * 0.6f), std::min(display.y - 60, 560.0f)),
                             ImGuiCond_FirstUseEver);
    ImGui::Begin("lightwarp");
    ImGui::Text("%s, %ux%u  (H: help)", fs::path(setup_.modelName).filename().string().c_str(), setup_.width, setup_.height);
    const float lastMs = frameMs_.empty() ? 0.0f : frameMs_.back();
    ImGui::Text("frame %.1f ms (%.1f fps)", lastMs, lastMs > 0 ? 1000.0f / lastMs : 0.0f);

    int mode = static_cast<int>(mode_);
    bool viewChanged = ImGui::RadioButton("final", &mode, 0);
    ImGui::SameLine();
    viewChanged |= ImGui::RadioButton("split", &mode, 1);
    ImGui::SameLine();
    viewChanged |= ImGui::RadioButton("curvature", &mode, 2);
    std::string chosenSlot;
    if (ImGui::BeginCombo("image", mode_ == ViewMode::Slot ? slot_.c_str() : "(pick a graph image)")) {
        for (const auto& node : setup_.nodes.nodes())
            for (const SlotInfo& output : node->typeInfo().outputs) {
                if (output.kind != SlotKind::Image) continue;
                const std::string slot = node->name() + "." + output.name;
                if (ImGui::Selectable(slot.c_str(), mode_ == ViewMode::Slot && slot == slot_)) chosenSlot = slot;
                if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", output.description.c_str());
            }
        ImGui::EndCombo();
    }
    try {
        if (!chosenSlot.empty())
            setView(ViewMode::Slot, chosenSlot);
        else if (viewChanged)
            setView(static_cast<ViewMode>(mode));
    } catch (const Error& error) {
        report(error.what(), true);
    }

    if (ImGui::Button("reset camera")) resetCamera();
    ImGui::SameLine();
    if (ImGui::Button("screenshot")) onKey(GLFW_KEY_P, 0);
    ImGui::SameLine();
    if (ImGui::Button("reload shaders")) onKey(GLFW_KEY_R, 0);
    static std::string graphPath;
    if (graphPath.empty()) graphPath = options_.graphFile.string();
    ImGui::InputText("graph file", &graphPath);
    try {
        if (ImGui::Button("save graph")) saveGraph(graphPath);
        ImGui::SameLine();
        if (ImGui::Button("load graph")) loadGraph(graphPath);
    } catch (const Error& error) {
        report(error.what(), true);
    }

    if (ImGui::CollapsingHeader("parameters", ImGuiTreeNodeFlags_DefaultOpen))
        if (const auto edit = drawParameterPanel(setup_.nodes)) applyParameter(edit->node, edit->param, edit->value);

    if (ImGui::CollapsingHeader("GPU timings", ImGuiTreeNodeFlags_DefaultOpen)) {
        const ProfileCapture& timings = loop_.profiler().capture();
        if (!frameMs_.empty())
            ImGui::PlotLines("frame ms", frameMs_.data(), int(frameMs_.size()), 0, nullptr, 0.0f, FLT_MAX, ImVec2(0, 50));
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
        int frames = int(options_.reportFrames);
        if (ImGui::InputInt("report frames", &frames)) options_.reportFrames = uint32_t(std::clamp(frames, 1, 10000));
        if (ImGui::Button("write profile report")) {
            try {
                writeReport();
            } catch (const Error& error) {
                report(error.what(), true);
            }
        }
    }
    ImGui::End();
}

std::string Viewer::summary() {
    std::vector<double> gpu;
    for (const FrameTiming& frame : loop_.profiler().capture().frames) gpu.push_back(frame.frameGpuMs);
    char line[320];
    int length =
        std::snprintf(line, sizeof line, "%llu frames at %ux%u, UI %s: frame %.1f ms median (wall), GPU %.1f ms median",
                      static_cast<unsigned long long>(presented_), setup_.width, setup_.height, options_.showUi ? "on" : "off",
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
