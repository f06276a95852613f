#pragma once
// The render graph: passes declare the resources they read and write by name; compile()
// validates the declarations, culls what no output needs, orders the passes by their
// dependencies, gives each transient resource memory (aliasing those whose lifetimes do
// not overlap) and derives every barrier and layout transition; execute() records a frame.
//
// Stages of compile(), in order (each a function in render_graph.cpp):
//   resolveResources -> buildDependencies -> cullPasses -> orderPasses
//   -> computeLifetimes -> allocateMemory -> planBarriers
//
// Resources are single-assignment: one pass writes a name. A pass that updates a resource
// in place declares `modify(input, output)`: the output is a new name for the same memory,
// which keeps the dependency graph explicit (a diffusion chain s0 -> s1 -> s2 ...).
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <vulkan/vulkan.h>

#include "lightwarp/pipeline.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

class Context;
class GpuProfiler;

// How a pass uses a resource. Each use implies its access flags, image layout and the
// usage flags the resource needs.
enum class ResourceUse {
    SampledRead,       // texture() in a shader
    StorageRead,       // imageLoad / readonly buffer
    StorageWrite,      // imageStore / writeonly buffer (previous content not kept)
    StorageReadWrite,  // read-modify-write (only through modify())
    ColorAttachment,   // raster color output
    DepthAttachment,   // raster depth output (tested and written)
    TransferRead,      // copy source
    TransferWrite,     // copy destination
    UniformRead,       // uniform buffer
    VertexRead,        // vertex or index buffer
};
const char* resourceUseName(ResourceUse use);
bool isWriteUse(ResourceUse use);

enum class PassQueue { Compute, Graphics, Transfer };

struct ImageSize {
    // Relative sizes are a fraction of the graph's output extent (1.0 = full resolution).
    enum class Mode { RelativeToOutput, Absolute } mode = Mode::RelativeToOutput;
    float scaleX = 1.0f, scaleY = 1.0f;
    uint32_t width = 0, height = 0;
    static ImageSize relative(float scale) { return {Mode::RelativeToOutput, scale, scale, 0, 0}; }
    static ImageSize absolute(uint32_t w, uint32_t h) { return {Mode::Absolute, 1, 1, w, h}; }
};

struct TransientImageDesc {
    ImageSize size;
    VkFormat format = VK_FORMAT_R16G16B16A16_SFLOAT;
    uint32_t mipLevels = 1;
};

struct Extent {
    uint32_t width = 0, height = 0;
    bool operator==(const Extent&) const = default;
};

// Where a resource imported from outside the graph is, and where it must be left.
struct ExternalState {
    VkPipelineStageFlags2 stage = VK_PIPELINE_STAGE_2_NONE;
    VkAccessFlags2 access = VK_ACCESS_2_NONE;
    VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
};

class RenderGraph;
class PassContext;

using PassExecute = std::function<void(PassContext&)>;

// What setup code of a pass sees: the declarations that make up its contract.
class PassBuilder {
public:
    void createImage(const std::string& name, const TransientImageDesc& desc, ResourceUse use);
    void createBuffer(const std::string& name, VkDeviceSize size, ResourceUse use);
    void read(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages = 0);
    // Writes the whole of an existing resource the graph did not create (imported).
    void write(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages = 0);
    void modify(const std::string& input, const std::string& output, ResourceUse use = ResourceUse::StorageReadWrite,
                VkPipelineStageFlags2 stages = 0);
    // A pass with side effects outside the graph (a readback, a present) is never culled.
    void keepAlive();

private:
    friend class RenderGraph;
    PassBuilder(RenderGraph& graph, uint32_t pass) : graph_(graph), pass_(pass) {}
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

    const Image& image(const std::string& name) const;
    const Buffer& buffer(const std::string& name) const;
    // Throws lw::Error naming `who` and the image unless it has the graph's output extent:
    // for per-pixel inputs that may have been imported at another size.
    void requireOutputExtent(const std::string& image, const std::string& who) const;
    // Descriptor for a shader variable, checked against the declared use and format.
    DescriptorResource storageImage(const std::string& shaderName, const std::string& resource) const;
    DescriptorResource sampledImage(const std::string& shaderName, const std::string& resource, VkSampler sampler) const;
    DescriptorResource storageBuffer(const std::string& shaderName, const std::string& resource) const;

private:
    friend class RenderGraph;
    PassContext(RenderGraph& graph, uint32_t pass, VkCommandBuffer cmd, const Context& context, DescriptorArena& arena,
                Extent extent, uint32_t frame)
        : graph_(graph), pass_(pass), cmd_(cmd), context_(context), arena_(arena), outputExtent_(extent), frame_(frame) {}
    ResourceUse declaredUse(const std::string& resource) const;
    RenderGraph& graph_;
    uint32_t pass_;
    VkCommandBuffer cmd_;
    const Context& context_;
    DescriptorArena& arena_;
    Extent outputExtent_;
    uint32_t frame_;
};

// One planned barrier of a compiled graph, for inspection, tests and the DOT export.
struct PlannedBarrier {
    std::string resource;
    VkPipelineStageFlags2 srcStage, dstStage;
    VkAccessFlags2 srcAccess, dstAccess;
    VkImageLayout oldLayout, newLayout;  // UNDEFINED/UNDEFINED for buffers
};

struct CompiledPassInfo {
    std::string name;
    std::vector<PlannedBarrier> barriersBefore;
    // Pixels of the largest image the pass writes (0 if it writes only buffers): tells
    // full-resolution passes, the unit of cost on a bandwidth-bound device.
    uint64_t largestWrittenPixels = 0;
};

struct GraphStatistics {
    uint32_t declaredPasses = 0, culledPasses = 0, barriers = 0;
    uint32_t transientResources = 0, memoryBlocks = 0;
    VkDeviceSize transientBytes = 0;  // sum of the transients' sizes
    VkDeviceSize allocatedBytes = 0;  // what the aliased blocks actually take
    double compileCpuMs = 0;
    // compile() calls over the graph's lifetime (kept across compiles): tests use it to
    // prove that a change did or did not recompile.
    uint64_t compileCount = 0;
};

class RenderGraph {
public:
    explicit RenderGraph(const Context& context, uint32_t framesInFlight = 2);
    ~RenderGraph();
    RenderGraph(const RenderGraph&) = delete;
    RenderGraph& operator=(const RenderGraph&) = delete;

    // --- declaration -------------------------------------------------------------------
    // Drops every pass and resource declaration (compiled state stays until compile()).
    void clear();
    void setOutputExtent(Extent extent);
    Extent outputExtent() const { return outputExtent_; }

    // `setup` declares the pass's resources now; `execute` records it every frame.
    void addPass(const std::string& name, PassQueue queue, const std::function<void(PassBuilder&)>& setup, PassExecute execute);
    void importImage(const std::string& name, const Image& image, ExternalState initial, ExternalState final);
    void importBuffer(const std::string& name, const Buffer& buffer, ExternalState initial, ExternalState final);
    // An output keeps its producers alive; after a frame it is left readable by transfers
    // (or in the final state of an imported resource).
    void markOutput(const std::string& name);

    // --- compile and execute -----------------------------------------------------------
    void compile();
    bool compiled() const { return compiled_; }
    // Declarations changed since compile() (a new pass, a new output extent).
    bool needsCompile() const { return !compiled_; }

    // Records every live pass into `cmd`; timestamps go to `profiler` when given.
    void record(VkCommandBuffer cmd, DescriptorArena& arena, GpuProfiler* profiler, uint32_t frame);
    // Convenience for tools and tests: records and submits one frame and waits for it.
    void executeAndWait(GpuProfiler* profiler = nullptr);

    // --- inspection --------------------------------------------------------------------
    const std::vector<CompiledPassInfo>& orderedPasses() const { return compiledPasses_; }
    std::vector<std::string> culledPasses() const;
    const GraphStatistics& statistics() const { return statistics_; }
    const Image& image(const std::string& name) const;
    const Buffer& buffer(const std::string& name) const;
    // Layout an image output is left in after a frame.
    VkImageLayout finalLayout(const std::string& name) const;
    // Two resources share memory (aliasing) after compile().
    bool sharesMemory(const std::string& a, const std::string& b) const;
    std::string toDot() const;

    // Test hook: drop one planned barrier so validation can prove it was needed.
    void removePlannedBarrierForTesting(const std::string& pass, const std::string& resource);

private:
    friend class PassBuilder;
    friend class PassContext;
    struct Use;
    struct PassRecord;
    struct ResourceRecord;
    struct PhysicalResource;
    struct MemoryBlock;
    struct BarrierSink {
        void* batch;
    };
    void appendBarrier(BarrierSink& sink, const PlannedBarrier& planned, uint32_t physicalIndex) const;
    std::vector<std::string> passNames() const;

    // compile() stages
    void resolveResources();
    void buildDependencies();
    void cullPasses();
    void orderPasses();
    void computeLifetimes();
    void allocateMemory();
    void planBarriers();

    uint32_t resourceIndex(const std::string& name) const;
    void declareUse(uint32_t pass, const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages, bool creates);
    Extent resolvedSize(const ImageSize& size) const;

    const Context& context_;
    uint32_t framesInFlight_;
    Extent outputExtent_{1, 1};
    bool compiled_ = false;

    std::vector<std::unique_ptr<PassRecord>> passes_;
    std::vector<std::unique_ptr<ResourceRecord>> resources_;
    std::unordered_map<std::string, uint32_t> resourceByName_;
    std::vector<std::unique_ptr<PhysicalResource>> physical_;
    std::vector<std::unique_ptr<MemoryBlock>> memoryBlocks_;
    std::vector<uint32_t> order_;  // live passes, in execution order
    std::vector<CompiledPassInfo> compiledPasses_;
    std::vector<PlannedBarrier> finalBarriers_;
    std::vector<uint32_t> finalPhysical_;
    std::vector<std::string> outputs_;
    GraphStatistics statistics_;
    std::unique_ptr<DescriptorArena> oneShotArena_;
};

}  // namespace lw
