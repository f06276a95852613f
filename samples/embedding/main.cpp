// An engine that owns its Vulkan instance, device, queue, images and command buffers and
// drops lightwarp's ShapeAnalysis and WarpedLighting into its frame (docs/embedding.md):
//   embedding [--model NAME|FILE] [--width W] [--height H] [--frames N] [--set node.param=value]...
//             [--validation] --out FILE.exr
// It renders its own G-buffer, imports it through a node of its own, records the graph
// into its own command buffers with two frames in flight, resizes once (from half size to
// W x H, half way through the N frames) and writes the warped lighting of the last frame.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "host_device.hpp"
#include "host_gbuffer.hpp"
#include "host_gbuffer_node.hpp"
#include "lightwarp/camera.hpp"
#include "lightwarp/context.hpp"
#include "lightwarp/environment_map.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/node_graph.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/readback.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/scene.hpp"
#include "lightwarp/shader.hpp"

namespace {

struct Options {
    std::string model = "default", out;
    uint32_t width = 320, height = 240, frames = 6;
    std::vector<std::string> assignments;
    bool validation = false;
};

uint32_t positive(const std::string& option, const std::string& text) {
    size_t used = 0;
    unsigned long value = 0;
    try {
        value = std::stoul(text, &used);
    } catch (const std::exception&) {
    }
    if (used != text.size() || value == 0 || value > 16384) throw std::runtime_error(option + " needs an integer in [1, 16384]");
    return uint32_t(value);
}

Options parse(int argc, char** argv) {
    Options options;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw std::runtime_error(arg + " needs a value");
            return argv[++i];
        };
        if (arg == "--model")
            options.model = value();
        else if (arg == "--out")
            options.out = value();
        else if (arg == "--width")
            options.width = positive(arg, value());
        else if (arg == "--height")
            options.height = positive(arg, value());
        else if (arg == "--frames")
            options.frames = positive(arg, value());
        else if (arg == "--set")
            options.assignments.push_back(value());
        else if (arg == "--validation")
            options.validation = true;
        else
            throw std::runtime_error("unknown option '" + arg + "'");
    }
    if (options.out.empty()) throw std::runtime_error("--out FILE.exr is required");
    const std::filesystem::path out(options.out), folder = out.parent_path().empty() ? "." : out.parent_path();
    if (out.extension() != ".exr" || !std::filesystem::is_directory(folder))
        throw std::runtime_error("--out " + options.out + ": needs a .exr file in an existing folder");
    if (options.frames < 2) throw std::runtime_error("--frames must be at least 2 (one before and one after the resize)");
    return options;
}

// The host's per-frame objects: two of them, so the CPU records a frame while the GPU
// runs the previous one.
struct FrameSlot {
    FrameSlot(const host::Device& device, const lw::Context& context) : device(device.device), arena(context) {
        VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        poolInfo.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
        poolInfo.queueFamilyIndex = device.queueFamily;
        host::check(vkCreateCommandPool(this->device, &poolInfo, nullptr, &pool), "vkCreateCommandPool");
        VkCommandBufferAllocateInfo allocate{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        allocate.commandPool = pool;
        allocate.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        allocate.commandBufferCount = 1;
        host::check(vkAllocateCommandBuffers(this->device, &allocate, &cmd), "vkAllocateCommandBuffers");
        VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        fenceInfo.flags = VK_FENCE_CREATE_SIGNALED_BIT;
        host::check(vkCreateFence(this->device, &fenceInfo, nullptr, &fence), "vkCreateFence");
    }
    ~FrameSlot() {
        vkDestroyFence(device, fence, nullptr);
        vkDestroyCommandPool(device, pool, nullptr);
    }
    void wait() const { host::check(vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences"); }

    VkDevice device;
    VkCommandPool pool = VK_NULL_HANDLE;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    lw::DescriptorArena arena;  // lightwarp's descriptor sets of this slot's frame
    std::unique_ptr<host::Buffer> readback;
};

// Everything that depends on the frame size: the host's targets, their lightwarp views.
struct SizedTargets {
    SizedTargets(const host::Device& device, const lw::Context& context, uint32_t width, uint32_t height)
        : host(device, width, height),
          normal(wrap(context, host.normal, "host.normal")),
          depth(wrap(context, host.depth, "host.depth")),
          albedo(wrap(context, host.albedo, "host.albedo")) {}
    static lw::Image wrap(const lw::Context& context, const host::Image& image, const char* name) {
        return lw::Image::wrap(context, image.image, {image.width, image.height, image.format, image.usage, 1}, name);
    }
    host::GBufferTargets host;
    lw::Image normal, depth, albedo;
};

void run(const Options& options) {
    const lw::Scene scene = lw::loadModel(options.model);
    host::Device device(options.validation);
    {
        // lightwarp objects live inside this scope: they die before the host's device.
        lw::ExternalDevice external{device.instance, device.physicalDevice, device.device,
                                    device.queue,    device.queueFamily,    &device.createInfo};
        lw::Context context(external);
        // The nodes make their pipelines and images at setup: they belong in this scope too.
        lw::NodeGraph nodes;
        nodes.addNode("ImportedGBuffer", "gbuffer");
        nodes.addNode("ShapeAnalysis", "shape");
        nodes.addNode("WarpedLighting", "lighting");
        for (const char* slot : {"normal", "depth"}) nodes.connect(std::string("gbuffer.") + slot, std::string("shape.") + slot);
        for (const char* slot : {"normal", "depth", "albedo"})
            nodes.connect(std::string("gbuffer.") + slot, std::string("lighting.") + slot);
        nodes.connect("shape.curvature", "lighting.curvature");
        nodes.addOutput("lighting.color");
        for (const std::string& assignment : options.assignments) nodes.setParam(assignment, "");

        std::vector<std::filesystem::path> shaderPaths = lw::packageShaderPaths();
        shaderPaths.emplace_back(EMBEDDING_SHADER_DIR);
        lw::ShaderCompiler compiler = lw::ShaderCompiler::fromEnvironment(shaderPaths);
        const auto environment = lw::EnvironmentMap::proceduralSky(context, compiler);
        host::GBufferRenderer gbuffer(device, compiler, scene);

        std::array<std::unique_ptr<FrameSlot>, 2> slots{std::make_unique<FrameSlot>(device, context),
                                                        std::make_unique<FrameSlot>(device, context)};
        lw::RenderGraph graph(context);
        lw::FrameInputs inputs;
        inputs.environment = environment.get();
        std::unique_ptr<SizedTargets> targets;
        auto resize = [&](uint32_t width, uint32_t height) {
            // Nothing may still use the old images or the graph's transient memory.
            for (auto& slot : slots) slot->wait();
            targets.reset();
            targets = std::make_unique<SizedTargets>(device, context, width, height);
            static_cast<host::ImportedGBufferNode&>(nodes.node("gbuffer"))
                .setImages(targets->normal, targets->depth, targets->albedo);
            inputs.camera = lw::frameBounds(scene.bounds, lw::Camera::Projection::Perspective, float(width) / float(height));
            graph.clear();
            graph.setOutputExtent({width, height});
            nodes.build(graph, context, compiler, inputs);
            graph.compile();
            const lw::Image& color = graph.image("lighting.color");
            for (auto& slot : slots)
                slot->readback = std::make_unique<host::Buffer>(
                    device, VkDeviceSize(width) * height * lw::formatTexelSize(color.format()), VK_BUFFER_USAGE_TRANSFER_DST_BIT);
        };

        const uint32_t resizeAt = options.frames / 2;
        resize(std::max(1u, options.width / 2), std::max(1u, options.height / 2));
        uint32_t last = 0;
        for (uint32_t frame = 0; frame < options.frames; ++frame) {
            if (frame == resizeAt) resize(options.width, options.height);
            const uint32_t index = frame % slots.size();
            FrameSlot& slot = *slots[index];
            slot.wait();
            host::check(vkResetFences(device.device, 1, &slot.fence), "vkResetFences");
            slot.arena.reset();
            host::check(vkResetCommandPool(device.device, slot.pool, 0), "vkResetCommandPool");
            inputs.frameNumber = frame;

            VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
            begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
            host::check(vkBeginCommandBuffer(slot.cmd, &begin), "vkBeginCommandBuffer");
            const uint32_t width = targets->host.normal.width, height = targets->host.normal.height;
            gbuffer.record(slot.cmd, targets->host, inputs.camera.view(),
                           inputs.camera.projectionMatrix(float(width) / float(height)));
            // The graph frees what a recompile replaced once this value is signalled.
            const lw::FrameSignal graphDone = graph.record(slot.cmd, slot.arena, nullptr, index);
            // The graph leaves its outputs readable by transfers: copy the lighting out.
            const lw::Image& color = graph.image("lighting.color");
            VkBufferImageCopy region{};
            region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            region.imageExtent = {width, height, 1};
            vkCmdCopyImageToBuffer(slot.cmd, color.handle(), graph.finalLayout("lighting.color"), slot.readback->buffer, 1,
                                   &region);
            VkMemoryBarrier2 toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
            toHost.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
            toHost.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
            toHost.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
            toHost.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
            VkDependencyInfo dependency{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
            dependency.memoryBarrierCount = 1;
            dependency.pMemoryBarriers = &toHost;
            vkCmdPipelineBarrier2(slot.cmd, &dependency);
            host::check(vkEndCommandBuffer(slot.cmd), "vkEndCommandBuffer");

            VkCommandBufferSubmitInfo cmdInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
            cmdInfo.commandBuffer = slot.cmd;
            VkSemaphoreSubmitInfo signal{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
            signal.semaphore = graphDone.semaphore;
            signal.value = graphDone.value;
            signal.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
            VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
            submit.commandBufferInfoCount = 1;
            submit.pCommandBufferInfos = &cmdInfo;
            submit.signalSemaphoreInfoCount = 1;
            submit.pSignalSemaphoreInfos = &signal;
            host::check(vkQueueSubmit2(device.queue, 1, &submit, slot.fence), "vkQueueSubmit2");
            last = index;
        }
        for (auto& slot : slots) slot->wait();

        const FrameSlot& final = *slots[last];
        const uint32_t width = options.width, height = options.height;
        const lw::Image& color = graph.image("lighting.color");
        const auto* bytes = static_cast<const std::byte*>(final.readback->mapped);
        const std::vector<float> rgba =
            lw::texelsToRGBA32F(color.format(), std::span(bytes, size_t(final.readback->size)), size_t(width) * height);
        lw::writeImage(options.out, width, height, 4, rgba, lw::ImageEncoding::Float32);
    }
    if (device.validationMessages() > 0)
        throw std::runtime_error(std::to_string(device.validationMessages()) + " validation messages");
}

}  // namespace

int main(int argc, char** argv) {
    try {
        run(parse(argc, argv));
        return 0;
    } catch (const std::exception& error) {
        std::fprintf(stderr, "embedding: %s\n", error.what());
        return 1;
    }
}
