#include "lightwarp/render_graph.hpp"

#include <algorithm>
#include <atomic>
#include <sstream>
#include <type_traits>

#include "lightwarp/barriers.hpp"
#include "lightwarp/context.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/gpu_profiler.hpp"

namespace lw {

// ------------------------------------------------------------------------------------
// Declaration
// ------------------------------------------------------------------------------------

namespace {

using Expects = UseDeclaration::Expects;

template <typename Resource>
constexpr Expects expectsOf() {
    return std::is_same_v<Resource, Image> ? Expects::Image : Expects::Buffer;
}

// Every declaration gets a generation no other declaration of any graph has, so a handle
// from another graph or from before a clear() is told apart.
uint32_t nextGeneration() {
    static std::atomic<uint32_t> counter{0};
    return ++counter;
}

}  // namespace

template <typename Resource>
ResourceHandle<Resource> PassBuilder::declare(UseDeclaration use) {
    use.expects = expectsOf<Resource>();
    const auto index = static_cast<uint32_t>(graph_.declaration_.passes[pass_].uses.size());
    graph_.declareUse(pass_, std::move(use));
    return {graph_.generation_, pass_, index};
}

ImageHandle PassBuilder::createImage(const std::string& name, const TransientImageDesc& desc, ResourceUse use) {
    if (!isWriteUse(use))
        throw Error("pass '" + graph_.declaration_.passes[pass_].name + "' creates '" + name + "' with a read use");
    return declare<Image>({UseDeclaration::Kind::Create, name, {}, use, 0, desc});
}

BufferHandle PassBuilder::createBuffer(const std::string& name, const TransientBufferDesc& desc, ResourceUse use) {
    if (!isWriteUse(use))
        throw Error("pass '" + graph_.declaration_.passes[pass_].name + "' creates '" + name + "' with a read use");
    return declare<Buffer>({UseDeclaration::Kind::Create, name, {}, use, 0, desc});
}

template <typename Resource>
ResourceHandle<Resource> PassBuilder::read(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages) {
    const PassDeclaration& pass = graph_.declaration_.passes[pass_];
    if (isWriteUse(use)) throw Error("pass '" + pass.name + "' reads '" + name + "' with a write use");
    // Binding one resource to two shader variables is one read.
    for (uint32_t u = 0; u < pass.uses.size(); ++u) {
        const UseDeclaration& existing = pass.uses[u];
        if (existing.kind == UseDeclaration::Kind::Read && existing.resource == name && existing.use == use &&
            existing.expects == expectsOf<Resource>())
            return {graph_.generation_, pass_, u};
    }
    return declare<Resource>({UseDeclaration::Kind::Read, name, {}, use, stages, {}});
}

template <typename Resource>
ResourceHandle<Resource> PassBuilder::write(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages) {
    if (!isWriteUse(use))
        throw Error("pass '" + graph_.declaration_.passes[pass_].name + "' writes '" + name + "' with a read use");
    return declare<Resource>({UseDeclaration::Kind::Write, name, {}, use, stages, {}});
}

template <typename Resource>
ResourceHandle<Resource> PassBuilder::modify(const std::string& input, const std::string& output, ResourceUse use,
                                             VkPipelineStageFlags2 stages) {
    if (!isWriteUse(use))
        throw Error("pass '" + graph_.declaration_.passes[pass_].name + "' modifies '" + input + "' with a read use");
    return declare<Resource>({UseDeclaration::Kind::Modify, input, output, use, stages, {}});
}

ImageHandle PassBuilder::readImage(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages) {
    return read<Image>(name, use, stages);
}
BufferHandle PassBuilder::readBuffer(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages) {
    return read<Buffer>(name, use, stages);
}
ImageHandle PassBuilder::writeImage(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages) {
    return write<Image>(name, use, stages);
}
BufferHandle PassBuilder::writeBuffer(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages) {
    return write<Buffer>(name, use, stages);
}
ImageHandle PassBuilder::modifyImage(const std::string& input, const std::string& output, ResourceUse use,
                                     VkPipelineStageFlags2 stages) {
    return modify<Image>(input, output, use, stages);
}
BufferHandle PassBuilder::modifyBuffer(const std::string& input, const std::string& output, ResourceUse use,
                                       VkPipelineStageFlags2 stages) {
    return modify<Buffer>(input, output, use, stages);
}

void PassBuilder::keepAlive() { graph_.declaration_.passes[pass_].keepAlive = true; }

void PassBuilder::cacheWhileUnchanged(std::function<uint64_t()> state) {
    if (!state) throw Error("pass '" + graph_.declaration_.passes[pass_].name + "': cacheWhileUnchanged without a state");
    graph_.declaration_.passes[pass_].cacheable = true;
    graph_.cacheStates_[pass_] = std::move(state);
    graph_.declarationChanged();
}

RenderGraph::RenderGraph(const Context& context) : context_(context), generation_(nextGeneration()) {
    declaration_.caching = true;
    VkSemaphoreTypeCreateInfo type{VK_STRUCTURE_TYPE_SEMAPHORE_TYPE_CREATE_INFO};
    type.semaphoreType = VK_SEMAPHORE_TYPE_TIMELINE;
    VkSemaphoreCreateInfo info{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    info.pNext = &type;
    check(vkCreateSemaphore(context.device(), &info, nullptr, &timeline_), "render graph timeline semaphore");
}

RenderGraph::~RenderGraph() {
    // The device's last use of anything the graph owns or retired may still be running.
    context_.waitIdle();
    retired_.clear();
    executes_.clear();
    allocation_.reset();
    oneShotArena_.reset();
    vkDestroySemaphore(context_.device(), timeline_, nullptr);
}

void RenderGraph::retire(Retired retired) {
    retired.lastFrame = lastRecordedFrame_;
    retired_.push_back(std::move(retired));
    releaseCompletedFrames();
}

void RenderGraph::releaseCompletedFrames() {
    if (retired_.empty()) return;
    uint64_t completed = 0;
    check(vkGetSemaphoreCounterValue(context_.device(), timeline_, &completed), "vkGetSemaphoreCounterValue");
    std::erase_if(retired_, [&](const Retired& r) { return r.lastFrame <= completed; });
}

void RenderGraph::clear() {
    retire({0, std::move(compiled_), std::move(allocation_), std::move(executes_)});
    executes_.clear();
    const Extent extent = declaration_.outputExtent;
    previousDeclaration_ = std::move(declaration_);
    previousGeneration_ = generation_;
    const bool caching = declaration_.caching;
    declaration_ = {};
    declaration_.outputExtent = extent;
    declaration_.caching = caching;
    cacheStates_.clear();
    generation_ = nextGeneration();  // the handles of the old declaration are stale
    imported_.clear();
    declarationChanged();
}

void RenderGraph::setOutputExtent(Extent extent) {
    if (extent.width == 0 || extent.height == 0) throw Error("render graph: output extent must be non-zero");
    if (extent == declaration_.outputExtent) return;
    declaration_.outputExtent = extent;
    declarationChanged();  // relative sizes change
}

void RenderGraph::setCaching(bool on) {
    if (on == declaration_.caching) return;
    declaration_.caching = on;
    declarationChanged();  // persistence and aliasing change
}

void RenderGraph::addPass(const std::string& name, PassQueue queue, const PassSetup& setup) {
    for (const PassDeclaration& pass : declaration_.passes)
        if (pass.name == name) throw Error("render graph: two passes named '" + name + "'");
    const auto pass = static_cast<uint32_t>(declaration_.passes.size());
    declaration_.passes.push_back({name, queue, {}, false, false});
    executes_.emplace_back();
    cacheStates_.emplace_back();
    declarationChanged();
    PassBuilder builder(*this, pass);
    executes_[pass] = setup(builder);
}

void RenderGraph::declareUse(uint32_t pass, UseDeclaration use) {
    declaration_.passes[pass].uses.push_back(std::move(use));
    declarationChanged();
}

void RenderGraph::importImage(const std::string& name, const Image& image, ExternalState initial, ExternalState final) {
    for (const ImportDeclaration& import : declaration_.imports)
        if (import.name == name) throw Error("render graph: resource '" + name + "' imported twice");
    declaration_.imports.push_back({name, true, image.desc(), {}, initial, final});
    imported_.push_back({&image, nullptr});
    declarationChanged();
}

void RenderGraph::importBuffer(const std::string& name, const Buffer& buffer, ExternalState initial, ExternalState final) {
    for (const ImportDeclaration& import : declaration_.imports)
        if (import.name == name) throw Error("render graph: resource '" + name + "' imported twice");
    declaration_.imports.push_back({name, false, {}, buffer.desc(), initial, final});
    imported_.push_back({nullptr, &buffer});
    declarationChanged();
}

void RenderGraph::markOutput(const std::string& name) {
    declaration_.outputs.push_back(name);
    declarationChanged();
}

// ------------------------------------------------------------------------------------
// Compile and allocate
// ------------------------------------------------------------------------------------

void RenderGraph::compile() {
    const auto start = std::chrono::steady_clock::now();
    const VkPhysicalDevice physicalDevice = context_.physicalDevice();
    DeviceSupport support{[physicalDevice](VkFormat format) {
                              VkFormatProperties properties;
                              vkGetPhysicalDeviceFormatProperties(physicalDevice, format, &properties);
                              return properties.optimalTilingFeatures;
                          },
                          [this](const PhysicalResource& physical) {
                              VkMemoryRequirements2 requirements{VK_STRUCTURE_TYPE_MEMORY_REQUIREMENTS_2};
                              if (physical.isImage) {
                                  const VkImageCreateInfo info = Image::createInfo(context_, physical.image, physical.name);
                                  VkDeviceImageMemoryRequirements query{VK_STRUCTURE_TYPE_DEVICE_IMAGE_MEMORY_REQUIREMENTS};
                                  query.pCreateInfo = &info;
                                  vkGetDeviceImageMemoryRequirements(context_.device(), &query, &requirements);
                              } else {
                                  const VkBufferCreateInfo info = Buffer::createInfo(physical.buffer, physical.name);
                                  VkDeviceBufferMemoryRequirements query{VK_STRUCTURE_TYPE_DEVICE_BUFFER_MEMORY_REQUIREMENTS};
                                  query.pCreateInfo = &info;
                                  vkGetDeviceBufferMemoryRequirements(context_.device(), &query, &requirements);
                              }
                              return requirements.memoryRequirements;
                          }};
    auto plan = std::make_unique<CompiledGraph>(compileGraph(declaration_, support));
    auto allocation = allocate(*plan);
    // Frames in flight may still use the previous plan's objects: retired, not destroyed.
    retire({0, std::move(compiled_), std::move(allocation_), {}});
    compiled_ = std::move(plan);
    allocation_ = std::move(allocation);
    changed_ = false;
    // New memory: every pass runs in the next frame, after the persistent images' prologue.
    lastStates_.assign(declaration_.passes.size(), std::nullopt);
    lastRuns_.assign(declaration_.passes.size(), true);
    prologueRecorded_ = false;
    statistics_ = compiled_->statistics;
    statistics_.compileCount = ++compileCount_;
    statistics_.compileCpuMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

std::unique_ptr<RenderGraph::Allocation> RenderGraph::allocate(const CompiledGraph& plan) const {
    auto allocation = std::make_unique<Allocation>();
    const size_t count = plan.physical.size();
    allocation->images.resize(count);
    allocation->buffers.resize(count);
    allocation->image.assign(count, nullptr);
    allocation->buffer.assign(count, nullptr);
    for (size_t i = 0; i < count; ++i) {
        const PhysicalResource& physical = plan.physical[i];
        if (!physical.transient()) {
            allocation->image[i] = imported_[physical.import].image;
            allocation->buffer[i] = imported_[physical.import].buffer;
        } else if (physical.first >= 0) {
            if (physical.isImage) {
                allocation->images[i] = Image::unbound(context_, physical.image, physical.name);
                allocation->image[i] = &allocation->images[i];
            } else {
                allocation->buffers[i] = Buffer::unbound(context_, physical.buffer, physical.name);
                allocation->buffer[i] = &allocation->buffers[i];
            }
        }
    }
    for (const MemoryBlockPlan& block : plan.blocks) {
        allocation->blocks.emplace_back(context_, VkMemoryRequirements{block.size, 1, block.memoryTypeBits},
                                        VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, "render graph block");
        for (uint32_t o : block.occupants) {
            if (plan.physical[o].isImage)
                allocation->images[o].bind(allocation->blocks.back().handle(), 0);
            else
                allocation->buffers[o].bind(allocation->blocks.back().handle(), 0);
        }
    }
    return allocation;
}

const CompiledGraph& RenderGraph::plan() const {
    if (!compiled_) throw Error("render graph: not compiled (call compile() first)");
    return *compiled_;
}

// ------------------------------------------------------------------------------------
// Record
// ------------------------------------------------------------------------------------

namespace {

class BarrierBatch {
public:
    void add(const PlannedBarrier& planned, const Image* image, const Buffer* buffer) {
        if (image) {
            images_.push_back(imageBarrier(image->handle(), image->aspect(),
                                           {planned.srcStage, planned.srcAccess, planned.oldLayout},
                                           {planned.dstStage, planned.dstAccess, planned.newLayout}));
            return;
        }
        VkBufferMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
        barrier.srcStageMask = planned.srcStage;
        barrier.srcAccessMask = planned.srcAccess;
        barrier.dstStageMask = planned.dstStage;
        barrier.dstAccessMask = planned.dstAccess;
        barrier.srcQueueFamilyIndex = barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        barrier.buffer = buffer->handle();
        barrier.size = VK_WHOLE_SIZE;
        buffers_.push_back(barrier);
    }
    void record(VkCommandBuffer cmd) {
        if (images_.empty() && buffers_.empty()) return;
        VkDependencyInfo dependency{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        dependency.imageMemoryBarrierCount = static_cast<uint32_t>(images_.size());
        dependency.pImageMemoryBarriers = images_.data();
        dependency.bufferMemoryBarrierCount = static_cast<uint32_t>(buffers_.size());
        dependency.pBufferMemoryBarriers = buffers_.data();
        vkCmdPipelineBarrier2(cmd, &dependency);
        images_.clear();
        buffers_.clear();
    }

private:
    std::vector<VkImageMemoryBarrier2> images_;
    std::vector<VkBufferMemoryBarrier2> buffers_;
};

}  // namespace

FrameSignal RenderGraph::record(VkCommandBuffer cmd, DescriptorArena& arena, GpuProfiler* profiler, uint32_t frame) {
    if (!compiled())
        throw Error("render graph: record() of a graph whose declarations changed since compile() (compile it first)");
    releaseCompletedFrames();
    const CompiledGraph& plan = *compiled_;
    if (profiler) {
        std::vector<std::string> names;
        for (const CompiledPass& pass : plan.passes) names.push_back(pass.name);
        profiler->beginFrame(cmd, frame, std::move(names));
    }
    BarrierBatch batch;
    auto addBarriers = [&](const std::vector<PlannedBarrier>& barriers) {
        for (const PlannedBarrier& barrier : barriers)
            batch.add(barrier, allocation_->image[barrier.physical], allocation_->buffer[barrier.physical]);
    };
    const bool freshMemory = !prologueRecorded_;
    if (freshMemory) {
        addBarriers(plan.persistentPrologue);
        prologueRecorded_ = true;
    }
    // A pass's state is read once per frame; a pass that does not run keeps the state its
    // outputs were made with.
    std::vector<bool> inputsChanged(declaration_.passes.size(), true);
    std::vector<std::optional<uint64_t>> states(declaration_.passes.size());
    for (const CompiledPass& pass : plan.passes) {
        if (!cacheStates_[pass.declared]) continue;
        states[pass.declared] = cacheStates_[pass.declared]();
        inputsChanged[pass.declared] = states[pass.declared] != lastStates_[pass.declared];
    }
    lastRuns_ = passesToRun(declaration_, plan, inputsChanged);
    for (const CompiledPass& pass : plan.passes)
        if (lastRuns_[pass.declared]) lastStates_[pass.declared] = states[pass.declared];
    for (uint32_t position = 0; position < plan.passes.size(); ++position) {
        const CompiledPass& pass = plan.passes[position];
        // A pass that does not run still gets its barriers: later passes' barriers were
        // planned after them (layouts, visibility), and persistent memory keeps its content.
        addBarriers(pass.barriersBefore);
        // A pass's time spans its barriers: their waits and layout changes exist for it. On
        // lavapipe a timestamp right after the barriers (with a raster pass earlier in the
        // frame) read the pass's end, so compute passes showed ~0 ms (docs/render_graph.md).
        if (profiler) profiler->beginPass(cmd, frame, position);
        batch.record(cmd);
        context_.beginLabel(cmd, pass.name);
        PassContext passContext(*this, pass.declared, cmd, context_, arena, declaration_.outputExtent, frame, freshMemory);
        try {
            if (executes_[pass.declared] && lastRuns_[pass.declared]) executes_[pass.declared](passContext);
        } catch (const Error& error) {
            throw Error("pass '" + pass.name + "': " + error.what());  // what was recording when a call failed
        }
        if (profiler) profiler->endPass(cmd, frame, position);
        context_.endLabel(cmd);
    }
    addBarriers(plan.finalBarriers);
    batch.record(cmd);
    return {timeline_, ++lastRecordedFrame_};
}

void RenderGraph::executeAndWait(GpuProfiler* profiler) {
    if (!compiled()) throw Error("render graph: executeAndWait() of a graph whose declarations changed since compile()");
    if (!oneShotArena_) oneShotArena_ = std::make_unique<DescriptorArena>(context_);
    oneShotArena_->reset();
    FrameSignal signal;
    context_.submitAndWait([&](VkCommandBuffer cmd) { signal = record(cmd, *oneShotArena_, profiler, 0); });
    // The frame is complete, and so is every earlier submission: tell the timeline.
    VkSemaphoreSignalInfo info{VK_STRUCTURE_TYPE_SEMAPHORE_SIGNAL_INFO};
    info.semaphore = signal.semaphore;
    info.value = signal.value;
    check(vkSignalSemaphore(context_.device(), &info), "vkSignalSemaphore");
    if (profiler) profiler->collect(0);
}

// ------------------------------------------------------------------------------------
// Inspection
// ------------------------------------------------------------------------------------

std::vector<std::string> RenderGraph::culledPasses() const {
    std::vector<std::string> names;
    for (uint32_t p : plan().culled) names.push_back(declaration_.passes[p].name);
    return names;
}

std::vector<std::string> RenderGraph::skippedPasses() const {
    std::vector<std::string> names;
    for (const CompiledPass& pass : plan().passes)
        if (pass.declared < lastRuns_.size() && !lastRuns_[pass.declared]) names.push_back(pass.name);
    return names;
}

const PhysicalResource& RenderGraph::physicalOf(const std::string& name) const {
    if (!compiled()) throw Error("render graph: '" + name + "' looked up before compile()");
    return compiled_->physicalOf(name);
}

const Image& RenderGraph::image(const std::string& name) const {
    const PhysicalResource& physical = physicalOf(name);
    if (!physical.isImage) throw Error("render graph: '" + name + "' is a buffer");
    const Image* image = allocation_->image[&physical - compiled_->physical.data()];
    if (!image) throw Error("render graph: '" + name + "' is not used by any live pass");
    return *image;
}

const Buffer& RenderGraph::buffer(const std::string& name) const {
    const PhysicalResource& physical = physicalOf(name);
    if (physical.isImage) throw Error("render graph: '" + name + "' is an image");
    const Buffer* buffer = allocation_->buffer[&physical - compiled_->physical.data()];
    if (!buffer) throw Error("render graph: '" + name + "' is not used by any live pass");
    return *buffer;
}

VkImageLayout RenderGraph::finalLayout(const std::string& name) const {
    const PhysicalResource& physical = physicalOf(name);
    if ((!physical.output && physical.transient()) || physical.first < 0)
        throw Error("render graph: '" + name + "' is not an output");
    return physical.layoutAfterFrame;
}

bool RenderGraph::sharesMemory(const std::string& a, const std::string& b) const {
    const PhysicalResource& pa = physicalOf(a);
    const PhysicalResource& pb = physicalOf(b);
    if (&pa == &pb) return true;
    return pa.block >= 0 && pa.block == pb.block;
}

void RenderGraph::removePlannedBarrierForTesting(const std::string& passName, const std::string& resource) {
    plan();  // throws before the first compile
    for (CompiledPass& pass : compiled_->passes) {
        if (pass.name != passName) continue;
        auto& barriers = pass.barriersBefore;
        auto it = std::find_if(barriers.begin(), barriers.end(), [&](const PlannedBarrier& b) { return b.resource == resource; });
        if (it != barriers.end()) {
            barriers.erase(it);
            return;
        }
    }
    throw Error("render graph: no planned barrier for '" + resource + "' before pass '" + passName + "'");
}

std::string RenderGraph::toDot() const {
    std::ostringstream dot;
    auto quoted = [](const std::string& text) {
        std::string escaped;
        for (char c : text) {
            if (c == '"') escaped += '\\';  // backslashes stay: DOT's \n line breaks
            escaped += c;
        }
        return "\"" + escaped + "\"";
    };
    dot << "digraph render_graph {\n  rankdir=LR;\n  node [fontname=\"Helvetica\"];\n";
    // Live or culled as of the last compile (every pass is live before the first).
    std::vector<bool> live(declaration_.passes.size(), true);
    if (compiled())
        for (uint32_t p : compiled_->culled) live[p] = false;
    for (size_t p = 0; p < declaration_.passes.size(); ++p) {
        const std::string& name = declaration_.passes[p].name;
        dot << "  " << quoted("pass:" + name)
            << " [shape=box, style=" << (live[p] ? "\"rounded,filled\", fillcolor=\"#cfe2ff\"" : "dashed, fontcolor=gray")
            << ", label=" << quoted(name + (live[p] ? "" : "\\n(culled)")) << "];\n";
    }
    auto resourceNode = [&](const std::string& name, bool isImage, VkFormat format, bool imported) {
        std::string label = name;
        if (isImage) label += std::string("\\n") + formatName(format);
        if (imported) label += "\\n(imported)";
        const bool output =
            std::find(declaration_.outputs.begin(), declaration_.outputs.end(), name) != declaration_.outputs.end();
        dot << "  " << quoted("res:" + name) << " [shape=" << (isImage ? "ellipse" : "cylinder")
            << (output ? ", peripheries=2" : "") << ", label=" << quoted(label) << "];\n";
    };
    for (const ImportDeclaration& import : declaration_.imports)
        resourceNode(import.name, import.isImage, import.image.format, true);
    for (const PassDeclaration& pass : declaration_.passes)
        for (const UseDeclaration& use : pass.uses) {
            if (use.kind == UseDeclaration::Kind::Create) {
                const auto* image = std::get_if<TransientImageDesc>(&use.created);
                resourceNode(use.resource, image != nullptr, image ? image->format : VK_FORMAT_UNDEFINED, false);
            } else if (use.kind == UseDeclaration::Kind::Modify) {
                // The output is what the input is; an input that does not resolve is drawn as an image.
                bool isImage = true;
                VkFormat format = VK_FORMAT_UNDEFINED;
                if (compiled()) {
                    const PhysicalResource& physical = compiled_->physicalOf(use.resource);
                    isImage = physical.isImage;
                    format = physical.image.format;
                }
                resourceNode(use.modifyOutput, isImage, format, false);
            }
        }
    for (size_t p = 0; p < declaration_.passes.size(); ++p) {
        const std::string style = live[p] ? "" : ", style=dashed, color=gray";
        const std::string node = quoted("pass:" + declaration_.passes[p].name);
        for (const UseDeclaration& use : declaration_.passes[p].uses) {
            const std::string resource = quoted("res:" + use.resource);
            const std::string label = " [label=" + quoted(resourceUseName(use.use)) + style + "];\n";
            if (use.kind == UseDeclaration::Kind::Read) {
                dot << "  " << resource << " -> " << node << label;
            } else if (use.kind == UseDeclaration::Kind::Modify) {
                dot << "  " << resource << " -> " << node << label;
                dot << "  " << node << " -> " << quoted("res:" + use.modifyOutput) << " [label=\"modify\"" << style << "];\n";
            } else {
                dot << "  " << node << " -> " << resource << label;
            }
        }
    }
    dot << "}\n";
    return dot.str();
}

// ------------------------------------------------------------------------------------
// PassContext
// ------------------------------------------------------------------------------------

namespace {

bool isStorageUse(ResourceUse use) {
    return use == ResourceUse::StorageRead || use == ResourceUse::StorageWrite || use == ResourceUse::StorageReadWrite;
}

// What the pass calls the resource: a modify()'s handle is that of its output.
const std::string& nameOf(const UseDeclaration& use) {
    return use.kind == UseDeclaration::Kind::Modify ? use.modifyOutput : use.resource;
}

}  // namespace

const std::string& PassContext::passName() const { return graph_.declaration_.passes[pass_].name; }

template <typename Resource>
const UseDeclaration& PassContext::declared(ResourceHandle<Resource> handle) const {
    const char* kind = std::is_same_v<Resource, Image> ? "an image" : "a buffer";
    if (!handle.valid()) throw Error("pass '" + passName() + "' binds " + kind + " handle that no declaration returned");
    if (handle.generation_ == graph_.previousGeneration_) {
        const PassDeclaration& owner = graph_.previousDeclaration_.passes[handle.pass_];
        throw Error("pass '" + passName() + "' binds '" + nameOf(owner.uses[handle.use_]) + "' through a handle of pass '" +
                    owner.name + "' from before the graph's last clear()");
    }
    if (handle.generation_ != graph_.generation_)  // what it stood for is gone
        throw Error("pass '" + passName() + "' binds " + kind +
                    " handle from another render graph or an older declaration of this one");
    const PassDeclaration& owner = graph_.declaration_.passes[handle.pass_];
    const UseDeclaration& use = owner.uses[handle.use_];
    if (handle.pass_ != pass_)
        throw Error("pass '" + passName() + "' binds '" + nameOf(use) + "' through a handle of pass '" + owner.name +
                    "' (a pass binds what it declared itself)");
    return use;
}

template <typename Resource>
uint32_t PassContext::physicalOf(ResourceHandle<Resource> handle) const {
    const CompiledGraph& plan = *graph_.compiled_;
    return plan.resources[plan.uses[pass_][handle.use_].resource].physical;
}

const Image& PassContext::image(ImageHandle handle) const {
    declared(handle);
    return *graph_.allocation_->image[physicalOf(handle)];  // a live pass's resources all exist
}

const Buffer& PassContext::buffer(BufferHandle handle) const {
    declared(handle);
    return *graph_.allocation_->buffer[physicalOf(handle)];
}

void PassContext::requireOutputExtent(ImageHandle handle, const std::string& who) const {
    const Image& input = image(handle);
    if (input.width() != outputExtent_.width || input.height() != outputExtent_.height)
        throw Error(who + ": input '" + nameOf(declared(handle)) + "' is " + std::to_string(input.width()) + "x" +
                    std::to_string(input.height()) + " but the graph's output extent is " + std::to_string(outputExtent_.width) +
                    "x" + std::to_string(outputExtent_.height));
}

bool PassContext::keptFromLastFrame(ImageHandle handle) const {
    declared(handle);
    // Persistent for caching alone is no promise: a cached pass's outputs may be rewritten.
    return !freshMemory_ && graph_.compiled_->physical[physicalOf(handle)].history;
}

DescriptorResource PassContext::storageImage(const std::string& shaderName, ImageHandle handle) const {
    const UseDeclaration& use = declared(handle);
    if (!isStorageUse(use.use))
        throw Error("pass '" + passName() + "' binds '" + nameOf(use) + "' as a storage image but declared it as " +
                    resourceUseName(use.use));
    const Image& target = *graph_.allocation_->image[physicalOf(handle)];
    return DescriptorResource::storageImage(shaderName, target.view(), target.format());
}

DescriptorResource PassContext::sampledImage(const std::string& shaderName, ImageHandle handle, VkSampler sampler) const {
    const UseDeclaration& use = declared(handle);
    if (use.use != ResourceUse::SampledRead)
        throw Error("pass '" + passName() + "' samples '" + nameOf(use) + "' but declared it as " + resourceUseName(use.use));
    return DescriptorResource::sampledImage(shaderName, graph_.allocation_->image[physicalOf(handle)]->view(), sampler);
}

DescriptorResource PassContext::storageBuffer(const std::string& shaderName, BufferHandle handle) const {
    const UseDeclaration& use = declared(handle);
    if (!isStorageUse(use.use))
        throw Error("pass '" + passName() + "' binds '" + nameOf(use) + "' as a storage buffer but declared it as " +
                    resourceUseName(use.use));
    return DescriptorResource::buffer(shaderName, graph_.allocation_->buffer[physicalOf(handle)]->handle());
}

}  // namespace lw
