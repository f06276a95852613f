#pragma once
// The render graph's compiler: declarations in, an immutable CompiledGraph out. It is pure:
// it touches no device, and what it must know of one (format features, memory
// requirements) comes in through DeviceSupport. RenderGraph (render_graph.hpp) feeds it
// the passes' declarations, then allocates and records what it planned.
//
// Stages of compileGraph(), in order (each a function in render_graph_compiler.cpp):
//   resolveResources (importResources, createResources, aliasModifyOutputs, resolveUses, resolveSizes, markOutputs)
//   -> buildDependencies -> orderPasses -> cullPasses -> computeLifetimes -> markPersistent -> planMemory
//   -> planBarriers
// passesToRun() then says, frame by frame, which live passes a cached graph records.
//
// Resources are single-assignment: one pass writes a name. A pass that updates a resource
// in place declares `modify(input, output)`: the output is a new name for the same memory,
// which keeps the dependency graph explicit (a diffusion chain s0 -> s1 -> s2 ...).
#include <cstdint>
#include <functional>
#include <string>
#include <unordered_map>
#include <variant>
#include <vector>

#include <vulkan/vulkan.h>

#include "lightwarp/barriers.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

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
VkAccessFlags2 accessOf(ResourceUse use);
// UNDEFINED for the buffer-only uses.
VkImageLayout layoutOf(ResourceUse use);

enum class PassQueue { Compute, Graphics, Transfer };
// The stages a use runs in when the pass does not name them.
VkPipelineStageFlags2 defaultStages(ResourceUse use, PassQueue queue);

struct ImageSize {
    // RelativeToOutput: a fraction of the graph's output extent, rounded to nearest (1.0 =
    // full resolution). RelativeToResource: a fraction of another image's size, rounded up
    // (half of a w x h image is ceil(w/2) x ceil(h/2), a pyramid's next level). Both follow
    // a resize without a rebuild of the passes.
    enum class Mode { RelativeToOutput, Absolute, RelativeToResource } mode = Mode::RelativeToOutput;
    float scaleX = 1.0f, scaleY = 1.0f;
    uint32_t width = 0, height = 0;
    std::string resource;  // RelativeToResource
    static ImageSize relative(float scale) { return {Mode::RelativeToOutput, scale, scale, 0, 0, {}}; }
    static ImageSize absolute(uint32_t w, uint32_t h) { return {Mode::Absolute, 1, 1, w, h, {}}; }
    static ImageSize relativeTo(std::string image, float scale) {
        return {Mode::RelativeToResource, scale, scale, 0, 0, std::move(image)};
    }
};

struct TransientImageDesc {
    ImageSize size;
    VkFormat format = VK_FORMAT_R16G16B16A16_SFLOAT;
    uint32_t mipLevels = 1;
    // A history: the content its passes leave is there for them in the next frame (progressive
    // accumulation reads its running mean back), caching or not. It is persistent and never
    // aliased; in the first frame of each allocation (a compile, a resize) it is undefined
    // (PassContext::keptFromLastFrame).
    bool keepContent = false;
    // Remade rather than kept: a pass's intermediate that a caching graph does not keep for its
    // readers (which would cost its memory in every frame, unaliased). Instead a frame in which
    // one of its readers runs runs its writers again (passesToRun). For what the writer's own
    // node reads right after it (the shape analysis's levels), whose passes change together;
    // not with keepContent, and not for an output, which is kept anyway.
    bool recomputed = false;
};

struct TransientBufferDesc {
    VkDeviceSize size = 0;
};

struct Extent {
    uint32_t width = 0, height = 0;
    bool operator==(const Extent&) const = default;
};

// Where a resource imported from outside the graph is at frame start, and where it must
// be left (layout UNDEFINED for buffers).
using ExternalState = ImageAccessState;

// --- declarations ------------------------------------------------------------------------

struct UseDeclaration {
    enum class Kind { Create, Read, Write, Modify } kind = Kind::Read;
    std::string resource;      // for Modify: the input
    std::string modifyOutput;  // Modify only: the new name of the same memory
    ResourceUse use = ResourceUse::StorageRead;
    VkPipelineStageFlags2 stages = 0;                               // 0: defaultStages(use, queue)
    std::variant<TransientImageDesc, TransientBufferDesc> created;  // Create only
    // Read, Write, Modify: what the pass's handle says the resource is (Any: not checked).
    enum class Expects { Any, Image, Buffer } expects = Expects::Any;
};

struct PassDeclaration {
    std::string name;
    PassQueue queue = PassQueue::Compute;
    std::vector<UseDeclaration> uses;
    bool keepAlive = false;  // side effects outside the graph: never culled
    // Its outputs may be kept from the last frame while its own inputs are unchanged
    // (PassBuilder::cacheWhileUnchanged): they become persistent when the graph caches.
    bool cacheable = false;
};

struct ImportDeclaration {
    std::string name;
    bool isImage = true;
    ImageDesc image;    // images: extent, format, the usage it was created with
    BufferDesc buffer;  // buffers: size and usage
    ExternalState initial, final;
};

struct GraphDeclaration {
    Extent outputExtent{1, 1};
    // Passes whose inputs did not change keep their outputs instead of running
    // (RenderGraph::setCaching); off, every pass runs every frame and nothing is persistent.
    bool caching = false;
    std::vector<PassDeclaration> passes;
    std::vector<ImportDeclaration> imports;
    std::vector<std::string> outputs;
};

struct PhysicalResource;

// What the compiler needs to know of the device: plain answers to two questions.
struct DeviceSupport {
    std::function<VkFormatFeatureFlags(VkFormat)> optimalTilingFeatures;
    // Of a transient with its final description (extent, format, usage; or size, usage).
    std::function<VkMemoryRequirements(const PhysicalResource&)> memoryRequirements;
};

// --- the compiled graph ------------------------------------------------------------------

// One barrier of a compiled graph (recorded, inspected by tests and drawn by the DOT export).
struct PlannedBarrier {
    std::string resource;   // name of the physical resource (its first name)
    uint32_t physical = 0;  // index into CompiledGraph::physical
    VkPipelineStageFlags2 srcStage = 0, dstStage = 0;
    VkAccessFlags2 srcAccess = 0, dstAccess = 0;
    VkImageLayout oldLayout = VK_IMAGE_LAYOUT_UNDEFINED, newLayout = VK_IMAGE_LAYOUT_UNDEFINED;  // buffers: UNDEFINED
};

struct ResolvedUse {
    uint32_t resource = 0;  // index into CompiledGraph::resources (the input's for Modify)
    ResourceUse use = ResourceUse::StorageRead;
    VkPipelineStageFlags2 stages = 0;  // defaults applied
};

struct CompiledPass {
    std::string name;
    uint32_t declared = 0;  // index of the pass in the declaration
    std::vector<PlannedBarrier> barriersBefore;
    // Pixels of the largest image the pass writes (0 if it writes only buffers): tells
    // full-resolution passes, the unit of cost on a bandwidth-bound device.
    uint64_t largestWrittenPixels = 0;
};

// A name of the graph. modify() outputs are names of their input's physical resource.
struct CompiledResource {
    std::string name;
    uint32_t physical = 0;
    int writer = -1;  // declared pass index, -1 for an import nothing writes
    bool output = false;
};

// Memory and object that one or more names live in.
struct PhysicalResource {
    std::string name;  // the first name it holds
    bool isImage = true;
    int import = -1;  // index into GraphDeclaration::imports, -1 for a transient
    bool output = false;
    // A cacheable pass writes it and another pass or the application reads it (but for a
    // recomputed one), or it was created with keepContent: its content is kept across frames
    // (never aliased), and every frame ends in the state it starts in.
    bool persistent = false;
    bool history = false;       // created with TransientImageDesc::keepContent (so also persistent)
    bool recomputed = false;    // created with TransientImageDesc::recomputed
    ImageDesc image;            // images: resolved extent, format, every usage any live pass needs
    BufferDesc buffer;          // buffers
    int first = -1, last = -1;  // positions in the execution order (-1: unused; outputs: last = passes.size())
    // Live passes that create, write or modify it (declared indices, execution order).
    std::vector<uint32_t> writers;
    int block = -1;  // transients: index into CompiledGraph::blocks
    VkMemoryRequirements requirements{};
    VkImageLayout layoutAfterFrame = VK_IMAGE_LAYOUT_UNDEFINED;  // images a live pass uses
    // Every stage and access any use involves (the first use's source scope).
    VkPipelineStageFlags2 allStages = 0;
    VkAccessFlags2 allAccesses = 0;
    bool transient() const { return import < 0; }
};

struct MemoryBlockPlan {
    VkDeviceSize size = 0;
    uint32_t memoryTypeBits = ~0u;
    std::vector<uint32_t> occupants;  // physical resources, all bound at offset 0
};

struct GraphStatistics {
    uint32_t declaredPasses = 0, culledPasses = 0, barriers = 0;
    uint32_t transientResources = 0, memoryBlocks = 0;
    VkDeviceSize transientBytes = 0;  // sum of the transients' sizes
    VkDeviceSize allocatedBytes = 0;  // what the aliased blocks actually take
    double compileCpuMs = 0;
    // compile() calls over a RenderGraph's lifetime (kept across compiles): tests use it to
    // prove that a change did or did not recompile.
    uint64_t compileCount = 0;
};

struct CompiledGraph {
    Extent outputExtent;
    std::vector<CompiledPass> passes;            // live passes, in execution order
    std::vector<uint32_t> culled;                // declared indices of culled passes
    std::vector<std::vector<ResolvedUse>> uses;  // per declared pass, parallel to its declared uses
    std::vector<CompiledResource> resources;
    std::unordered_map<std::string, uint32_t> resourceByName;
    std::vector<PhysicalResource> physical;
    std::vector<MemoryBlockPlan> blocks;
    // After the last pass: outputs left readable by transfers, imports in their final state,
    // persistent resources back in the state the next frame starts in.
    std::vector<PlannedBarrier> finalBarriers;
    // Before the first frame of a new allocation: persistent images from UNDEFINED to the
    // layout every frame starts in.
    std::vector<PlannedBarrier> persistentPrologue;
    GraphStatistics statistics;

    // Throws lw::Error for an unknown name.
    uint32_t resource(const std::string& name) const;
    const PhysicalResource& physicalOf(const std::string& name) const { return physical[resources[resource(name)].physical]; }
};

// Validates and plans; throws lw::Error naming the pass and the resource.
CompiledGraph compileGraph(const GraphDeclaration& declaration, const DeviceSupport& device);

// Which passes a frame records, per declared pass (culled ones: false). `inputsChanged`, per
// declared pass, says that the pass's own inputs changed (its state, or it is not
// cacheable, or the graph does not cache). A live pass runs when its inputs changed, when it
// reads an import (whose content the graph cannot see) or a resource that a running pass
// writes, when another writer of the same physical resource runs (a modify() chain
// rewrites its memory from the first writer on), or when a running pass reads a recomputed
// resource it writes (TransientImageDesc::recomputed: not kept, so remade). Every pass runs
// when the graph does not cache.
std::vector<bool> passesToRun(const GraphDeclaration& declaration, const CompiledGraph& plan,
                              const std::vector<bool>& inputsChanged);

}  // namespace lw
