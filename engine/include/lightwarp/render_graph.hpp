#pragma once
// The render graph: passes declare the resources they read and write by name and get typed
// handles back, through which their execute callbacks bind them; compile()
// hands the declarations to the pure compiler (render_graph_compiler.hpp: validation,
// order, culling, lifetimes, aliasing, barriers), then creates and places the transients it
// planned; record() records a frame. Objects a recompile or clear() replaces are destroyed
// only once the frames that used them are complete (see record()).
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "lightwarp/pipeline.hpp"
#include "lightwarp/render_graph_compiler.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

class Context;
class GpuProfiler;

class RenderGraph;
class PassBuilder;
class PassContext;

// A resource as one pass declared it: what PassBuilder returns and the pass's execute
// callback binds (ImageHandle, BufferHandle; distinct types, so an image cannot be bound
// where a buffer is expected). Binding one is indexing, not a lookup by name. It is valid
// only in the pass that declared it and for the declaration it came from (clear() starts a
// new one); PassContext throws lw::Error naming the pass and the resource otherwise. Names
// stay the identity of resources across passes and nodes, and in errors, DOT and reports.
template <typename Resource>
class ResourceHandle {
public:
    ResourceHandle() = default;  // invalid
    bool valid() const { return generation_ != 0; }
    bool operator==(const ResourceHandle&) const = default;

private:
    friend class PassBuilder;
    friend class PassContext;
    ResourceHandle(uint32_t generation, uint32_t pass, uint32_t use) : generation_(generation), pass_(pass), use_(use) {}
    uint32_t generation_ = 0;  // of the graph's declaration (unique per graph and clear(); 0: invalid)
    uint32_t pass_ = 0;        // declared pass index
    uint32_t use_ = 0;         // index into that pass's uses
};
using ImageHandle = ResourceHandle<Image>;
using BufferHandle = ResourceHandle<Buffer>;

using PassExecute = std::function<void(PassContext&)>;
// Declares a pass's resources and returns its execute callback, which captures the handles.
using PassSetup = std::function<PassExecute(PassBuilder&)>;

// What setup code of a pass sees: the declarations that make up its contract. Reading,
// writing or modifying an existing resource names it (it may come from another pass or
// node) and says whether it is an image or a buffer; compile() checks that it is.
class PassBuilder {
public:
    ImageHandle createImage(const std::string& name, const TransientImageDesc& desc, ResourceUse use);
    BufferHandle createBuffer(const std::string& name, const TransientBufferDesc& desc, ResourceUse use);
    ImageHandle readImage(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages = 0);
    BufferHandle readBuffer(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages = 0);
    // Writes the whole of an existing resource the graph did not create (imported).
    ImageHandle writeImage(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages = 0);
    BufferHandle writeBuffer(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages = 0);
    // Updates `input` in place; the handle is that of `output` (the same memory).
    ImageHandle modifyImage(const std::string& input, const std::string& output, ResourceUse use = ResourceUse::StorageReadWrite,
                            VkPipelineStageFlags2 stages = 0);
    BufferHandle modifyBuffer(const std::string& input, const std::string& output,
                              ResourceUse use = ResourceUse::StorageReadWrite, VkPipelineStageFlags2 stages = 0);
    // A pass with side effects outside the graph (a readback, a present) is never culled.
    void keepAlive();
    // The pass's outputs depend only on what it reads from the graph and on `state` (a hash of
    // its parameters, the camera, the scene, ...: whatever its execute callback reads from
    // outside the graph). While state() returns what it returned last frame and nothing it
    // reads changed, a caching graph keeps its outputs and does not record it
    // (RenderGraph::setCaching).
    void cacheWhileUnchanged(std::function<uint64_t()> state);

private:
    friend class RenderGraph;
    PassBuilder(RenderGraph& graph, uint32_t pass) : graph_(graph), pass_(pass) {}
    template <typename Resource>
    ResourceHandle<Resource> declare(UseDeclaration use);
    template <typename Resource>
    ResourceHandle<Resource> read(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages);
    template <typename Resource>
    ResourceHandle<Resource> write(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages);
    template <typename Resource>
    ResourceHandle<Resource> modify(const std::string& input, const std::string& output, ResourceUse use,
                                    VkPipelineStageFlags2 stages);
    RenderGraph& graph_;
    uint32_t pass_;
};

// What the execute callback of a pass sees while it records.
class PassContext {
public:
    VkCommandBuffer cmd() const { return cmd_; }
    const Context& context() const { return context_; }
    DescriptorArena& descriptors() const { return arena_; }
    Extent outputExtent() const { return outputExtent_; }
    uint32_t frameIndex() const { return frame_; }

    const Image& image(ImageHandle image) const;
    const Buffer& buffer(BufferHandle buffer) const;
    // Throws lw::Error naming `who` and the image unless it has the graph's output extent:
    // for per-pixel inputs that may have been imported at another size.
    void requireOutputExtent(ImageHandle image, const std::string& who) const;
    // Whether `image` holds what this frame's passes left in it last frame: a history
    // (TransientImageDesc::keepContent) outside the first frame of its allocation.
    bool keptFromLastFrame(ImageHandle image) const;
    // Descriptor for a shader variable, checked against the declared use and format.
    DescriptorResource storageImage(const std::string& shaderName, ImageHandle image) const;
    DescriptorResource sampledImage(const std::string& shaderName, ImageHandle image, VkSampler sampler) const;
    DescriptorResource storageBuffer(const std::string& shaderName, BufferHandle buffer) const;

private:
    friend class RenderGraph;
    PassContext(RenderGraph& graph, uint32_t pass, VkCommandBuffer cmd, const Context& context, DescriptorArena& arena,
                Extent extent, uint32_t frame, bool freshMemory)
        : graph_(graph),
          pass_(pass),
          cmd_(cmd),
          context_(context),
          arena_(arena),
          outputExtent_(extent),
          frame_(frame),
          freshMemory_(freshMemory) {}
    // The declaration behind a handle; throws unless this pass declared it in the graph's
    // current declaration.
    template <typename Resource>
    const UseDeclaration& declared(ResourceHandle<Resource> handle) const;
    template <typename Resource>
    uint32_t physicalOf(ResourceHandle<Resource> handle) const;
    const std::string& passName() const;
    RenderGraph& graph_;
    uint32_t pass_;
    VkCommandBuffer cmd_;
    const Context& context_;
    DescriptorArena& arena_;
    Extent outputExtent_;
    uint32_t frame_;
    bool freshMemory_;  // the first frame of the graph's allocation
};

// What a submitter signals on the graph's timeline semaphore when the recorded frame
// completes: objects retired by a recompile or clear() are destroyed once it reaches them.
struct FrameSignal {
    VkSemaphore semaphore = VK_NULL_HANDLE;
    uint64_t value = 0;
};

class RenderGraph {
public:
    explicit RenderGraph(const Context& context);
    // Waits for the device, then destroys what the graph owns.
    ~RenderGraph();
    RenderGraph(const RenderGraph&) = delete;
    RenderGraph& operator=(const RenderGraph&) = delete;

    // --- declaration -------------------------------------------------------------------
    // Drops every pass and resource declaration; the pass callbacks (and what they own)
    // are kept until the frames recorded with them complete.
    void clear();
    void setOutputExtent(Extent extent);
    Extent outputExtent() const { return declaration_.outputExtent; }
    // On (the default), a frame records only the passes whose inputs changed
    // (passesToRun): what cacheable passes write for others becomes persistent, which costs
    // memory that aliasing would otherwise share. Off, every pass runs every frame.
    void setCaching(bool on);
    bool caching() const { return declaration_.caching; }

    // `setup` declares the pass's resources now and returns the callback that records it
    // every frame (nullptr: nothing to record).
    void addPass(const std::string& name, PassQueue queue, const PassSetup& setup);
    void importImage(const std::string& name, const Image& image, ExternalState initial, ExternalState final);
    void importBuffer(const std::string& name, const Buffer& buffer, ExternalState initial, ExternalState final);
    // An output keeps its producers alive; after a frame it is left readable by transfers
    // (or in the final state of an imported resource).
    void markOutput(const std::string& name);

    // --- compile and execute -----------------------------------------------------------
    // Compiles the declarations and creates the transients. Safe with frames in flight: the
    // previous transients are retired, not destroyed.
    void compile();
    bool compiled() const { return compiled_ != nullptr && !changed_; }
    // Declarations changed since compile() (a new pass, a new output extent).
    bool needsCompile() const { return !compiled(); }
    // What compile() planned; throws before the first compile().
    const CompiledGraph& plan() const;

    // Records every live pass into `cmd`; timestamps go to `profiler` when given. Throws
    // lw::Error unless compiled. The submission must signal the returned value.
    FrameSignal record(VkCommandBuffer cmd, DescriptorArena& arena, GpuProfiler* profiler, uint32_t frame);
    // Convenience for tools and tests: records and submits one frame and waits for it.
    void executeAndWait(GpuProfiler* profiler = nullptr);

    // --- inspection --------------------------------------------------------------------
    const std::vector<CompiledPass>& orderedPasses() const { return plan().passes; }
    std::vector<std::string> culledPasses() const;
    // Live passes the last record() kept from the frame before instead of recording them.
    std::vector<std::string> skippedPasses() const;
    const GraphStatistics& statistics() const { return statistics_; }
    // By name, for the application (readback after a frame); passes bind through handles.
    const Image& image(const std::string& name) const;
    const Buffer& buffer(const std::string& name) const;
    // Layout an image output is left in after a frame.
    VkImageLayout finalLayout(const std::string& name) const;
    // Two resources share memory (aliasing) after compile().
    bool sharesMemory(const std::string& a, const std::string& b) const;
    std::string toDot() const;
    // Objects retired by recompiles and clear() whose frames are not known complete yet.
    size_t retiredCount() const { return retired_.size(); }

    // Test hook: drop one planned barrier so validation can prove it was needed.
    void removePlannedBarrierForTesting(const std::string& pass, const std::string& resource);

private:
    friend class PassBuilder;
    friend class PassContext;
    // The device objects of one compile: per physical resource, its image or buffer.
    struct Allocation {
        std::vector<DeviceMemory> blocks;
        std::vector<Image> images;  // per physical resource (empty for buffers and imports)
        std::vector<Buffer> buffers;
        std::vector<const Image*> image;
        std::vector<const Buffer*> buffer;
    };
    // What must outlive the frames recorded with it.
    struct Retired {
        uint64_t lastFrame = 0;  // timeline value of the last frame that may use it
        std::unique_ptr<CompiledGraph> plan;
        std::unique_ptr<Allocation> allocation;
        std::vector<PassExecute> executes;
    };
    void declareUse(uint32_t pass, UseDeclaration use);
    void declarationChanged() { changed_ = true; }
    std::unique_ptr<Allocation> allocate(const CompiledGraph& plan) const;
    void releaseCompletedFrames();
    void retire(Retired retired);
    const PhysicalResource& physicalOf(const std::string& name) const;

    const Context& context_;
    GraphDeclaration declaration_;
    uint32_t generation_;  // of declaration_: what its handles carry
    // The declaration before the last clear(), so that an error can name what its stale
    // handles stood for.
    GraphDeclaration previousDeclaration_;
    uint32_t previousGeneration_ = 0;
    std::vector<PassExecute> executes_;  // per declared pass
    // Per declared pass: cacheWhileUnchanged's state (empty: not cacheable), and what it
    // returned when the pass last ran under the current plan (empty: not run yet).
    std::vector<std::function<uint64_t()>> cacheStates_;
    std::vector<std::optional<uint64_t>> lastStates_;
    std::vector<bool> lastRuns_;     // per declared pass, of the last record()
    bool prologueRecorded_ = false;  // persistentPrologue, once per allocation
    struct Imported {
        const Image* image = nullptr;
        const Buffer* buffer = nullptr;
    };
    std::vector<Imported> imported_;  // per declared import
    bool changed_ = true;
    // The last compile; its callbacks are executes_ while !changed_.
    std::unique_ptr<CompiledGraph> compiled_;
    std::unique_ptr<Allocation> allocation_;
    GraphStatistics statistics_;
    uint64_t compileCount_ = 0;

    VkSemaphore timeline_ = VK_NULL_HANDLE;
    uint64_t lastRecordedFrame_ = 0;
    std::vector<Retired> retired_;
    std::unique_ptr<DescriptorArena> oneShotArena_;
};

}  // namespace lw
