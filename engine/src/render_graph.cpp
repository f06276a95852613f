#include "lightwarp/render_graph.hpp"

#include <algorithm>
#include <map>
#include <queue>
#include <set>
#include <sstream>

#include "lightwarp/barriers.hpp"
#include "lightwarp/context.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/gpu_profiler.hpp"

namespace lw {

// ------------------------------------------------------------------------------------
// What each use implies
// ------------------------------------------------------------------------------------

const char* resourceUseName(ResourceUse use) {
    switch (use) {
        case ResourceUse::SampledRead: return "sampled read";
        case ResourceUse::StorageRead: return "storage read";
        case ResourceUse::StorageWrite: return "storage write";
        case ResourceUse::StorageReadWrite: return "storage read-write";
        case ResourceUse::ColorAttachment: return "color attachment";
        case ResourceUse::DepthAttachment: return "depth attachment";
        case ResourceUse::TransferRead: return "transfer read";
        case ResourceUse::TransferWrite: return "transfer write";
        case ResourceUse::UniformRead: return "uniform read";
        case ResourceUse::VertexRead: return "vertex read";
    }
    return "?";
}

bool isWriteUse(ResourceUse use) {
    switch (use) {
        case ResourceUse::StorageWrite:
        case ResourceUse::StorageReadWrite:
        case ResourceUse::ColorAttachment:
        case ResourceUse::DepthAttachment:
        case ResourceUse::TransferWrite: return true;
        default: return false;
    }
}

namespace {

bool isBufferOnlyUse(ResourceUse use) { return use == ResourceUse::UniformRead || use == ResourceUse::VertexRead; }
bool isImageOnlyUse(ResourceUse use) {
    return use == ResourceUse::SampledRead || use == ResourceUse::ColorAttachment || use == ResourceUse::DepthAttachment;
}

VkAccessFlags2 accessOf(ResourceUse use) {
    switch (use) {
        case ResourceUse::SampledRead: return VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
        case ResourceUse::StorageRead: return VK_ACCESS_2_SHADER_STORAGE_READ_BIT;
        case ResourceUse::StorageWrite: return VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
        case ResourceUse::StorageReadWrite: return VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
        case ResourceUse::ColorAttachment: return VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT;
        case ResourceUse::DepthAttachment:
            return VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
        case ResourceUse::TransferRead: return VK_ACCESS_2_TRANSFER_READ_BIT;
        case ResourceUse::TransferWrite: return VK_ACCESS_2_TRANSFER_WRITE_BIT;
        case ResourceUse::UniformRead: return VK_ACCESS_2_UNIFORM_READ_BIT;
        case ResourceUse::VertexRead: return VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_2_INDEX_READ_BIT;
    }
    return VK_ACCESS_2_NONE;
}

VkImageLayout layoutOf(ResourceUse use) {
    switch (use) {
        case ResourceUse::SampledRead: return VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        case ResourceUse::StorageRead:
        case ResourceUse::StorageWrite:
        case ResourceUse::StorageReadWrite: return VK_IMAGE_LAYOUT_GENERAL;
        case ResourceUse::ColorAttachment: return VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        case ResourceUse::DepthAttachment: return VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
        case ResourceUse::TransferRead: return VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        case ResourceUse::TransferWrite: return VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        default: return VK_IMAGE_LAYOUT_UNDEFINED;
    }
}

VkImageUsageFlags imageUsageOf(ResourceUse use) {
    switch (use) {
        case ResourceUse::SampledRead: return VK_IMAGE_USAGE_SAMPLED_BIT;
        case ResourceUse::StorageRead:
        case ResourceUse::StorageWrite:
        case ResourceUse::StorageReadWrite: return VK_IMAGE_USAGE_STORAGE_BIT;
        case ResourceUse::ColorAttachment: return VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
        case ResourceUse::DepthAttachment: return VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
        case ResourceUse::TransferRead: return VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        case ResourceUse::TransferWrite: return VK_IMAGE_USAGE_TRANSFER_DST_BIT;
        default: return 0;
    }
}

VkBufferUsageFlags bufferUsageOf(ResourceUse use) {
    switch (use) {
        case ResourceUse::StorageRead:
        case ResourceUse::StorageWrite:
        case ResourceUse::StorageReadWrite: return VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
        case ResourceUse::TransferRead: return VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
        case ResourceUse::TransferWrite: return VK_BUFFER_USAGE_TRANSFER_DST_BIT;
        case ResourceUse::UniformRead: return VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT;
        case ResourceUse::VertexRead: return VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
        default: return 0;
    }
}

VkPipelineStageFlags2 defaultStages(ResourceUse use, PassQueue queue) {
    switch (use) {
        case ResourceUse::ColorAttachment: return VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
        case ResourceUse::DepthAttachment:
            return VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
        case ResourceUse::TransferRead:
        case ResourceUse::TransferWrite: return VK_PIPELINE_STAGE_2_COPY_BIT;
        case ResourceUse::VertexRead: return VK_PIPELINE_STAGE_2_VERTEX_INPUT_BIT;
        default:
            if (queue == PassQueue::Graphics)
                return VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
            if (queue == PassQueue::Transfer) return VK_PIPELINE_STAGE_2_COPY_BIT;
            return VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
    }
}

constexpr VkAccessFlags2 kWriteAccesses = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT |
                                          VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT;

// Where a transient output is left after each frame: ready to be copied out.
constexpr ResourceUse kOutputFinalUse = ResourceUse::TransferRead;

}  // namespace

// ------------------------------------------------------------------------------------
// Records
// ------------------------------------------------------------------------------------

struct RenderGraph::Use {
    enum class Kind { Create, Read, Write, ModifyInput } kind;
    std::string name;
    ResourceUse use;
    VkPipelineStageFlags2 stages;
    std::string modifyOutput;  // for ModifyInput
    uint32_t resource = 0;     // resolved by compile()
};

struct RenderGraph::PassRecord {
    std::string name;
    PassQueue queue;
    PassExecute execute;
    std::vector<Use> uses;
    std::vector<TransientImageDesc> createdImages;  // parallel to Create uses of images
    bool keepAlive = false;
    bool live = false;
    std::set<uint32_t> dependsOn;
    // Planned by compile(): barriers recorded before the pass.
    std::vector<PlannedBarrier> barriers;
    std::vector<uint32_t> barrierPhysical;
};

struct RenderGraph::ResourceRecord {
    std::string name;
    bool isImage = true;
    bool imported = false;
    TransientImageDesc imageDesc;
    VkDeviceSize bufferSize = 0;
    const Image* importedImage = nullptr;
    const Buffer* importedBuffer = nullptr;
    ExternalState initial, final;
    int writer = -1;   // pass index
    int aliasOf = -1;  // resource whose memory a modify() output reuses
    bool output = false;
    uint32_t physical = 0;
};

struct RenderGraph::PhysicalResource {
    std::string name;  // the first resource name it holds
    bool isImage = true;
    bool imported = false;
    Image ownedImage;
    Buffer ownedBuffer;
    const Image* image = nullptr;
    const Buffer* buffer = nullptr;
    TransientImageDesc imageDesc;
    VkDeviceSize bufferSize = 0;
    VkImageUsageFlags imageUsage = 0;
    VkBufferUsageFlags bufferUsage = 0;
    ExternalState initial, final;
    bool output = false;
    int first = -1, last = -1;  // positions in the execution order
    int block = -1;
    // Every stage and access any use of it involves (the aliasing barrier's source scope).
    VkPipelineStageFlags2 allStages = 0;
    VkAccessFlags2 allAccesses = 0;
};

struct RenderGraph::MemoryBlock {
    DeviceMemory memory;
    VkDeviceSize size = 0;
    uint32_t typeBits = ~0u;
    std::vector<uint32_t> occupants;  // physical resources
};

// ------------------------------------------------------------------------------------
// Declaration
// ------------------------------------------------------------------------------------

void PassBuilder::createImage(const std::string& name, const TransientImageDesc& desc, ResourceUse use) {
    if (!isWriteUse(use)) throw Error("pass '" + graph_.passes_[pass_]->name + "' creates '" + name + "' with a read use");
    graph_.passes_[pass_]->createdImages.push_back(desc);
    graph_.declareUse(pass_, name, use, 0, true);
}

void PassBuilder::createBuffer(const std::string& name, VkDeviceSize size, ResourceUse use) {
    if (!isWriteUse(use)) throw Error("pass '" + graph_.passes_[pass_]->name + "' creates '" + name + "' with a read use");
    TransientImageDesc asBuffer;
    asBuffer.format = VK_FORMAT_UNDEFINED;  // marks a buffer
    asBuffer.size = ImageSize::absolute(static_cast<uint32_t>(size), 0);
    graph_.passes_[pass_]->createdImages.push_back(asBuffer);
    graph_.declareUse(pass_, name, use, 0, true);
}

void PassBuilder::read(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages) {
    if (isWriteUse(use)) throw Error("pass '" + graph_.passes_[pass_]->name + "' reads '" + name + "' with a write use");
    graph_.declareUse(pass_, name, use, stages, false);
}

void PassBuilder::write(const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages) {
    if (!isWriteUse(use)) throw Error("pass '" + graph_.passes_[pass_]->name + "' writes '" + name + "' with a read use");
    graph_.declareUse(pass_, name, use, stages, false);
    graph_.passes_[pass_]->uses.back().kind = RenderGraph::Use::Kind::Write;
}

void PassBuilder::modify(const std::string& input, const std::string& output, ResourceUse use, VkPipelineStageFlags2 stages) {
    if (!isWriteUse(use)) throw Error("pass '" + graph_.passes_[pass_]->name + "' modifies '" + input + "' with a read use");
    graph_.declareUse(pass_, input, use, stages, false);
    auto& declared = graph_.passes_[pass_]->uses.back();
    declared.kind = RenderGraph::Use::Kind::ModifyInput;
    declared.modifyOutput = output;
}

void PassBuilder::keepAlive() { graph_.passes_[pass_]->keepAlive = true; }

RenderGraph::RenderGraph(const Context& context, uint32_t framesInFlight) : context_(context), framesInFlight_(framesInFlight) {}

RenderGraph::~RenderGraph() = default;

void RenderGraph::clear() {
    passes_.clear();
    resources_.clear();
    resourceByName_.clear();
    outputs_.clear();
    compiled_ = false;
}

void RenderGraph::setOutputExtent(Extent extent) {
    if (extent.width == 0 || extent.height == 0) throw Error("render graph: output extent must be non-zero");
    if (extent == outputExtent_) return;
    outputExtent_ = extent;
    compiled_ = false;  // relative sizes change
}

void RenderGraph::addPass(const std::string& name, PassQueue queue, const std::function<void(PassBuilder&)>& setup,
                          PassExecute execute) {
    for (const auto& pass : passes_)
        if (pass->name == name) throw Error("render graph: two passes named '" + name + "'");
    auto pass = std::make_unique<PassRecord>();
    pass->name = name;
    pass->queue = queue;
    pass->execute = std::move(execute);
    passes_.push_back(std::move(pass));
    PassBuilder builder(*this, static_cast<uint32_t>(passes_.size() - 1));
    setup(builder);
    compiled_ = false;
}

void RenderGraph::declareUse(uint32_t pass, const std::string& name, ResourceUse use, VkPipelineStageFlags2 stages,
                             bool creates) {
    PassRecord& record = *passes_[pass];
    for (const Use& existing : record.uses) {
        const bool sameRead = existing.name == name && existing.use == use && !creates && existing.kind == Use::Kind::Read;
        if (sameRead) return;  // binding one resource to two shader variables is fine
        if (existing.name == name || existing.modifyOutput == name)
            throw Error("pass '" + record.name + "' declares '" + name + "' twice (" + resourceUseName(existing.use) + ", " +
                        resourceUseName(use) + ")");
    }
    record.uses.push_back({creates ? Use::Kind::Create : Use::Kind::Read, name, use, stages, {}, 0});
}

void RenderGraph::importImage(const std::string& name, const Image& image, ExternalState initial, ExternalState final) {
    if (resourceByName_.count(name)) throw Error("render graph: resource '" + name + "' imported twice");
    auto record = std::make_unique<ResourceRecord>();
    record->name = name;
    record->imported = true;
    record->importedImage = &image;
    record->imageDesc.format = image.format();
    record->initial = initial;
    record->final = final;
    resourceByName_[name] = static_cast<uint32_t>(resources_.size());
    resources_.push_back(std::move(record));
    compiled_ = false;
}

void RenderGraph::importBuffer(const std::string& name, const Buffer& buffer, ExternalState initial, ExternalState final) {
    if (resourceByName_.count(name)) throw Error("render graph: resource '" + name + "' imported twice");
    auto record = std::make_unique<ResourceRecord>();
    record->name = name;
    record->isImage = false;
    record->imported = true;
    record->importedBuffer = &buffer;
    record->bufferSize = buffer.size();
    record->initial = initial;
    record->final = final;
    resourceByName_[name] = static_cast<uint32_t>(resources_.size());
    resources_.push_back(std::move(record));
    compiled_ = false;
}

void RenderGraph::markOutput(const std::string& name) {
    outputs_.push_back(name);
    compiled_ = false;
}

// ------------------------------------------------------------------------------------
// Compile
// ------------------------------------------------------------------------------------

void RenderGraph::compile() {
    const auto start = std::chrono::steady_clock::now();
    compiled_ = false;
    // Resources created by passes are re-derived from the declarations on every compile.
    std::erase_if(resources_, [](const std::unique_ptr<ResourceRecord>& r) { return !r->imported; });
    resourceByName_.clear();
    for (uint32_t i = 0; i < resources_.size(); ++i) {
        resources_[i]->writer = -1;
        resources_[i]->output = false;
        resourceByName_[resources_[i]->name] = i;
    }
    physical_.clear();
    memoryBlocks_.clear();
    order_.clear();
    compiledPasses_.clear();
    finalBarriers_.clear();
    statistics_ = {.compileCount = statistics_.compileCount + 1};

    resolveResources();
    buildDependencies();
    orderPasses();
    cullPasses();
    computeLifetimes();
    allocateMemory();
    planBarriers();

    statistics_.declaredPasses = static_cast<uint32_t>(passes_.size());
    statistics_.culledPasses = static_cast<uint32_t>(passes_.size() - order_.size());
    statistics_.compileCpuMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    compiled_ = true;
}

uint32_t RenderGraph::resourceIndex(const std::string& name) const {
    auto it = resourceByName_.find(name);
    if (it == resourceByName_.end()) throw Error("render graph: unknown resource '" + name + "'");
    return it->second;
}

void RenderGraph::resolveResources() {
    // Creations first, so reads may name a resource whose pass is declared later.
    for (uint32_t p = 0; p < passes_.size(); ++p) {
        PassRecord& pass = *passes_[p];
        size_t created = 0;
        auto addResource = [&](const std::string& name) -> ResourceRecord& {
            if (auto it = resourceByName_.find(name); it != resourceByName_.end()) {
                const ResourceRecord& existing = *resources_[it->second];
                throw Error("pass '" + pass.name + "' creates '" + name + "', which " +
                            (existing.imported ? std::string("is imported")
                                               : "pass '" + passes_[existing.writer]->name + "' already writes"));
            }
            resourceByName_[name] = static_cast<uint32_t>(resources_.size());
            resources_.push_back(std::make_unique<ResourceRecord>());
            resources_.back()->name = name;
            resources_.back()->writer = static_cast<int>(p);
            return *resources_.back();
        };
        for (Use& use : pass.uses) {
            if (use.kind == Use::Kind::Create) {
                const TransientImageDesc& desc = pass.createdImages.at(created++);
                ResourceRecord& record = addResource(use.name);
                record.isImage = desc.format != VK_FORMAT_UNDEFINED;
                if (record.isImage)
                    record.imageDesc = desc;
                else
                    record.bufferSize = desc.size.width;
            } else if (use.kind == Use::Kind::ModifyInput) {
                addResource(use.modifyOutput);
            }
        }
    }
    for (uint32_t p = 0; p < passes_.size(); ++p) {
        PassRecord& pass = *passes_[p];
        for (Use& use : pass.uses) {
            auto it = resourceByName_.find(use.name);
            if (it == resourceByName_.end()) {
                if (use.kind == Use::Kind::Write)
                    throw Error("pass '" + pass.name + "' writes '" + use.name + "', which is neither created nor imported");
                throw Error("pass '" + pass.name + "' reads '" + use.name + "', which no pass writes and nothing imports");
            }
            use.resource = it->second;
            ResourceRecord& resource = *resources_[use.resource];
            if (use.kind == Use::Kind::Write) {
                if (!resource.imported)
                    throw Error("pass '" + pass.name + "' writes '" + use.name + "', which pass '" +
                                passes_[resource.writer]->name + "' creates (use modify() to update it)");
                if (resource.writer >= 0 && resource.writer != int(p))
                    throw Error("passes '" + passes_[resource.writer]->name + "' and '" + pass.name + "' both write '" +
                                use.name + "'");
                resource.writer = static_cast<int>(p);
            }
            if (use.kind == Use::Kind::ModifyInput) {
                ResourceRecord& output = *resources_[resourceIndex(use.modifyOutput)];
                output.isImage = resource.isImage;
                output.imageDesc = resource.imageDesc;
                output.bufferSize = resource.bufferSize;
                output.aliasOf = static_cast<int>(use.resource);
            }
            // Uses that cannot apply to the kind or format of the resource.
            const char* kind = resource.isImage ? "an image" : "a buffer";
            if ((resource.isImage && isBufferOnlyUse(use.use)) || (!resource.isImage && isImageOnlyUse(use.use)))
                throw Error("pass '" + pass.name + "' uses '" + use.name + "' as " + resourceUseName(use.use) + ", but it is " +
                            kind);
            if (resource.isImage) {
                const VkFormat format = resource.imageDesc.format;
                if (use.use == ResourceUse::DepthAttachment && !isDepthFormat(format))
                    throw Error("pass '" + pass.name + "' uses '" + use.name + "' as depth attachment, but its format " +
                                formatName(format) + " is not a depth format");
                if (use.use == ResourceUse::ColorAttachment && isDepthFormat(format))
                    throw Error("pass '" + pass.name + "' uses '" + use.name + "' as color attachment, but its format " +
                                formatName(format) + " is a depth format");
                VkFormatProperties properties;
                vkGetPhysicalDeviceFormatProperties(context_.physicalDevice(), format, &properties);
                const VkFormatFeatureFlags features = properties.optimalTilingFeatures;
                const bool storage = use.use == ResourceUse::StorageRead || use.use == ResourceUse::StorageWrite ||
                                     use.use == ResourceUse::StorageReadWrite;
                if (storage && !(features & VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT))
                    throw Error("pass '" + pass.name + "' uses '" + use.name + "' as " + resourceUseName(use.use) +
                                ", but this device has no storage images of format " + formatName(format));
                if (use.use == ResourceUse::SampledRead && !(features & VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT))
                    throw Error("pass '" + pass.name + "' samples '" + use.name + "', but format " + formatName(format) +
                                " cannot be sampled on this device");
                if (resource.imported && (resource.importedImage->desc().usage & imageUsageOf(use.use)) != imageUsageOf(use.use))
                    throw Error("pass '" + pass.name + "' uses imported image '" + use.name + "' as " + resourceUseName(use.use) +
                                ", but it was created without that usage");
            } else if (resource.imported &&
                       (resource.importedBuffer->desc().usage & bufferUsageOf(use.use)) != bufferUsageOf(use.use)) {
                throw Error("pass '" + pass.name + "' uses imported buffer '" + use.name + "' as " + resourceUseName(use.use) +
                            ", but it was created without that usage");
            }
            if (use.stages == 0) use.stages = defaultStages(use.use, pass.queue);
        }
    }
    for (const std::string& name : outputs_) {
        auto it = resourceByName_.find(name);
        if (it == resourceByName_.end()) throw Error("render graph: output '" + name + "' is not a resource of the graph");
        resources_[it->second]->output = true;
    }
}

void RenderGraph::buildDependencies() {
    for (auto& pass : passes_) pass->dependsOn.clear();
    for (uint32_t p = 0; p < passes_.size(); ++p) {
        for (const Use& use : passes_[p]->uses) {
            const ResourceRecord& resource = *resources_[use.resource];
            if (use.kind == Use::Kind::Create) continue;
            if (resource.writer >= 0 && resource.writer != int(p)) passes_[p]->dependsOn.insert(resource.writer);
            if (use.kind != Use::Kind::ModifyInput) continue;
            // The modified memory is the input's: every other reader of the input first.
            for (uint32_t q = 0; q < passes_.size(); ++q) {
                if (q == p) continue;
                for (const Use& other : passes_[q]->uses)
                    if (other.resource == use.resource && other.kind == Use::Kind::Read) passes_[p]->dependsOn.insert(q);
            }
        }
    }
}

void RenderGraph::orderPasses() {
    // Kahn's algorithm over every pass; ties keep declaration order, so the order is stable.
    std::vector<uint32_t> pending(passes_.size(), 0);
    std::vector<std::vector<uint32_t>> dependents(passes_.size());
    for (uint32_t p = 0; p < passes_.size(); ++p) {
        pending[p] = static_cast<uint32_t>(passes_[p]->dependsOn.size());
        for (uint32_t d : passes_[p]->dependsOn) dependents[d].push_back(p);
    }
    std::priority_queue<uint32_t, std::vector<uint32_t>, std::greater<>> ready;
    for (uint32_t p = 0; p < passes_.size(); ++p)
        if (pending[p] == 0) ready.push(p);
    std::vector<uint32_t> sorted;
    while (!ready.empty()) {
        const uint32_t p = ready.top();
        ready.pop();
        sorted.push_back(p);
        for (uint32_t next : dependents[p])
            if (--pending[next] == 0) ready.push(next);
    }
    if (sorted.size() != passes_.size()) {
        // Walk dependencies among the unsorted passes until one repeats: that is a cycle.
        uint32_t at = 0;
        while (pending[at] == 0) ++at;
        std::vector<uint32_t> path;
        std::vector<int> seenAt(passes_.size(), -1);
        while (seenAt[at] < 0) {
            seenAt[at] = static_cast<int>(path.size());
            path.push_back(at);
            for (uint32_t d : passes_[at]->dependsOn)
                if (pending[d] != 0) {
                    at = d;
                    break;
                }
        }
        std::string cycle;
        for (size_t i = seenAt[at]; i < path.size(); ++i) cycle = passes_[path[i]]->name + " -> " + cycle;
        throw Error("render graph: cycle between passes: " + cycle + passes_[at]->name);
    }
    order_ = std::move(sorted);
}

void RenderGraph::cullPasses() {
    std::vector<uint32_t> stack;
    for (auto& pass : passes_) pass->live = false;
    for (const auto& resource : resources_)
        if (resource->output && resource->writer >= 0) stack.push_back(resource->writer);
    for (uint32_t p = 0; p < passes_.size(); ++p)
        if (passes_[p]->keepAlive) stack.push_back(p);
    if (stack.empty()) throw Error("render graph: no pass writes an output (mark one with markOutput)");
    while (!stack.empty()) {
        const uint32_t p = stack.back();
        stack.pop_back();
        if (passes_[p]->live) continue;
        passes_[p]->live = true;
        for (uint32_t d : passes_[p]->dependsOn) stack.push_back(d);
    }
    std::erase_if(order_, [&](uint32_t p) { return !passes_[p]->live; });
}

void RenderGraph::computeLifetimes() {
    // One physical resource per name, except modify() outputs, which share their input's.
    for (auto& resource : resources_) {
        if (resource->aliasOf >= 0) continue;
        auto physical = std::make_unique<PhysicalResource>();
        physical->name = resource->name;
        physical->isImage = resource->isImage;
        physical->imported = resource->imported;
        physical->image = resource->importedImage;
        physical->buffer = resource->importedBuffer;
        physical->imageDesc = resource->imageDesc;
        physical->bufferSize = resource->bufferSize;
        physical->initial = resource->initial;
        physical->final = resource->final;
        resource->physical = static_cast<uint32_t>(physical_.size());
        physical_.push_back(std::move(physical));
    }
    for (auto& resource : resources_) {
        int root = static_cast<int>(&resource - &resources_[0]);
        while (resources_[root]->aliasOf >= 0) root = resources_[root]->aliasOf;
        resource->physical = resources_[root]->physical;
        if (resource->output) physical_[resource->physical]->output = true;
    }
    for (size_t position = 0; position < order_.size(); ++position) {
        const PassRecord& pass = *passes_[order_[position]];
        for (const Use& use : pass.uses) {
            PhysicalResource& physical = *physical_[resources_[use.resource]->physical];
            if (physical.first < 0) physical.first = static_cast<int>(position);
            physical.last = static_cast<int>(position);
            physical.imageUsage |= imageUsageOf(use.use);
            physical.bufferUsage |= bufferUsageOf(use.use);
            physical.allStages |= use.stages;
            physical.allAccesses |= accessOf(use.use);
        }
    }
    for (auto& physical : physical_) {
        if (!physical->output || physical->first < 0) continue;
        physical->last = static_cast<int>(order_.size());  // outputs live past the frame
        if (!physical->imported) {
            physical->imageUsage |= imageUsageOf(kOutputFinalUse);
            physical->bufferUsage |= bufferUsageOf(kOutputFinalUse);
            physical->allStages |= defaultStages(kOutputFinalUse, PassQueue::Transfer);
            physical->allAccesses |= accessOf(kOutputFinalUse);
        }
    }
}

Extent RenderGraph::resolvedSize(const ImageSize& size) const {
    if (size.mode == ImageSize::Mode::Absolute) return {size.width, size.height};
    return {std::max(1u, static_cast<uint32_t>(outputExtent_.width * size.scaleX + 0.5f)),
            std::max(1u, static_cast<uint32_t>(outputExtent_.height * size.scaleY + 0.5f))};
}

void RenderGraph::allocateMemory() {
    std::vector<uint32_t> transients;
    for (uint32_t i = 0; i < physical_.size(); ++i) {
        PhysicalResource& physical = *physical_[i];
        if (physical.imported || physical.first < 0) continue;
        if (physical.isImage) {
            const Extent size = resolvedSize(physical.imageDesc.size);
            physical.ownedImage = Image::unbound(
                context_, {size.width, size.height, physical.imageDesc.format, physical.imageUsage, physical.imageDesc.mipLevels},
                physical.name);
            physical.image = &physical.ownedImage;
        } else {
            physical.ownedBuffer = Buffer::unbound(context_, {physical.bufferSize, physical.bufferUsage}, physical.name);
            physical.buffer = &physical.ownedBuffer;
        }
        transients.push_back(i);
    }
    auto requirements = [&](uint32_t i) {
        const PhysicalResource& physical = *physical_[i];
        return physical.isImage ? physical.image->memoryRequirements() : physical.buffer->memoryRequirements();
    };
    // Largest first, each into the first block whose occupants all live at other times.
    std::vector<VkMemoryRequirements> needs(physical_.size());
    for (uint32_t i : transients) needs[i] = requirements(i);
    std::stable_sort(transients.begin(), transients.end(), [&](uint32_t a, uint32_t b) { return needs[a].size > needs[b].size; });
    for (uint32_t i : transients) {
        PhysicalResource& physical = *physical_[i];
        statistics_.transientBytes += needs[i].size;
        // Outputs are read after the frame, maybe while the next one runs: never shared.
        auto fits = [&](const MemoryBlock& block) {
            if (physical.output || (block.typeBits & needs[i].memoryTypeBits) == 0) return false;
            return std::all_of(block.occupants.begin(), block.occupants.end(), [&](uint32_t o) {
                return !physical_[o]->output && (physical_[o]->last < physical.first || physical.last < physical_[o]->first);
            });
        };
        auto block = std::find_if(memoryBlocks_.begin(), memoryBlocks_.end(), [&](const auto& b) { return fits(*b); });
        if (block == memoryBlocks_.end()) {
            memoryBlocks_.push_back(std::make_unique<MemoryBlock>());
            block = memoryBlocks_.end() - 1;
        }
        (*block)->occupants.push_back(i);
        (*block)->size = std::max((*block)->size, needs[i].size);
        (*block)->typeBits &= needs[i].memoryTypeBits;
        physical.block = static_cast<int>(block - memoryBlocks_.begin());
    }
    for (auto& block : memoryBlocks_) {
        VkMemoryRequirements combined{block->size, 1, block->typeBits};
        block->memory = DeviceMemory(context_, combined, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, "render graph block");
        statistics_.allocatedBytes += block->size;
        for (uint32_t o : block->occupants) {
            PhysicalResource& physical = *physical_[o];
            if (physical.isImage)
                physical.ownedImage.bind(block->memory.handle(), 0);
            else
                physical.ownedBuffer.bind(block->memory.handle(), 0);
        }
    }
    statistics_.transientResources = static_cast<uint32_t>(transients.size());
    statistics_.memoryBlocks = static_cast<uint32_t>(memoryBlocks_.size());
}

void RenderGraph::planBarriers() {
    struct State {
        bool touched = false;
        VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
        VkPipelineStageFlags2 writeStages = 0;
        VkAccessFlags2 writeAccess = 0;
        VkPipelineStageFlags2 readStages = 0;  // reads since the last write
        VkPipelineStageFlags2 visibleStages = 0;
        VkAccessFlags2 visibleAccess = 0;  // what the last write was made visible to
    };
    std::vector<State> states(physical_.size());

    // The first use in a frame follows whatever last touched the same memory: the
    // resource itself in the previous frame, or another resource aliased with it.
    auto firstUseSource = [&](const PhysicalResource& physical) -> ExternalState {
        if (physical.imported) return physical.initial;
        ExternalState source{physical.allStages, physical.allAccesses & kWriteAccesses, VK_IMAGE_LAYOUT_UNDEFINED};
        for (uint32_t o : memoryBlocks_[physical.block]->occupants) {
            source.stage |= physical_[o]->allStages;
            source.access |= physical_[o]->allAccesses & kWriteAccesses;
        }
        return source;
    };

    auto transition = [&](uint32_t p, State& state, VkPipelineStageFlags2 stages, VkAccessFlags2 access,
                          VkImageLayout layout) -> std::optional<PlannedBarrier> {
        const PhysicalResource& physical = *physical_[p];
        PlannedBarrier barrier{physical.name,
                               0,
                               stages,
                               0,
                               access,
                               VK_IMAGE_LAYOUT_UNDEFINED,
                               physical.isImage ? layout : VK_IMAGE_LAYOUT_UNDEFINED};
        const bool writes = (access & kWriteAccesses) != 0;
        if (!state.touched) {
            const ExternalState source = firstUseSource(physical);
            barrier.srcStage = source.stage;
            barrier.srcAccess = source.access;
            barrier.oldLayout = physical.isImage ? source.layout : VK_IMAGE_LAYOUT_UNDEFINED;
            state = {};
            state.touched = true;
        } else {
            const bool layoutChange = physical.isImage && state.layout != layout;
            if (writes || layoutChange) {
                barrier.srcStage = state.writeStages | state.readStages;
                barrier.srcAccess = state.writeAccess;
            } else {
                const bool visible = (state.visibleStages & stages) == stages && (state.visibleAccess & access) == access;
                if (state.writeStages == 0 || visible) {
                    state.readStages |= stages;
                    return std::nullopt;
                }
                barrier.srcStage = state.writeStages;
                barrier.srcAccess = state.writeAccess;
            }
            barrier.oldLayout = physical.isImage ? state.layout : VK_IMAGE_LAYOUT_UNDEFINED;
        }
        if (barrier.srcStage == 0) barrier.srcStage = VK_PIPELINE_STAGE_2_NONE;
        state.layout = layout;
        if (writes) {
            state.writeStages = stages;
            state.writeAccess = access & kWriteAccesses;
            state.readStages = 0;
            state.visibleStages = 0;  // a write is visible to no one until a barrier says so
            state.visibleAccess = 0;
        } else {
            state.readStages |= stages;
            state.visibleStages |= stages;
            state.visibleAccess |= access;
        }
        return barrier;
    };

    for (uint32_t position = 0; position < order_.size(); ++position) {
        PassRecord& pass = *passes_[order_[position]];
        pass.barriers.clear();
        pass.barrierPhysical.clear();
        for (const Use& use : pass.uses) {
            const uint32_t p = resources_[use.resource]->physical;
            if (auto barrier = transition(p, states[p], use.stages, accessOf(use.use), layoutOf(use.use))) {
                pass.barriers.push_back(*barrier);
                pass.barrierPhysical.push_back(p);
            }
        }
        uint64_t largestWrite = 0;
        for (const Use& use : pass.uses) {
            const PhysicalResource& physical = *physical_[resources_[use.resource]->physical];
            if (isWriteUse(use.use) && physical.isImage)
                largestWrite = std::max<uint64_t>(largestWrite, uint64_t(physical.image->width()) * physical.image->height());
        }
        compiledPasses_.push_back({pass.name, pass.barriers, largestWrite});
        statistics_.barriers += static_cast<uint32_t>(pass.barriers.size());
    }

    // Leave outputs readable by transfers, and imports in the state their owner expects.
    finalPhysical_.clear();
    for (uint32_t p = 0; p < physical_.size(); ++p) {
        const PhysicalResource& physical = *physical_[p];
        if (!states[p].touched) continue;
        ExternalState target;
        if (physical.imported) {
            if (physical.final.layout == VK_IMAGE_LAYOUT_UNDEFINED && physical.final.stage == VK_PIPELINE_STAGE_2_NONE) continue;
            target = physical.final;
        } else if (physical.output) {
            target = {defaultStages(kOutputFinalUse, PassQueue::Transfer), accessOf(kOutputFinalUse), layoutOf(kOutputFinalUse)};
        } else {
            continue;
        }
        State& state = states[p];
        PlannedBarrier barrier{physical.name,
                               state.writeStages | state.readStages,
                               target.stage,
                               state.writeAccess,
                               target.access,
                               physical.isImage ? state.layout : VK_IMAGE_LAYOUT_UNDEFINED,
                               physical.isImage ? (target.layout == VK_IMAGE_LAYOUT_UNDEFINED ? state.layout : target.layout)
                                                : VK_IMAGE_LAYOUT_UNDEFINED};
        if (barrier.srcStage == 0) barrier.srcStage = VK_PIPELINE_STAGE_2_NONE;
        finalBarriers_.push_back(barrier);
        finalPhysical_.push_back(p);
    }
    statistics_.barriers += static_cast<uint32_t>(finalBarriers_.size());
}

// ------------------------------------------------------------------------------------
// Execute
// ------------------------------------------------------------------------------------

namespace {

struct BarrierBatch {
    std::vector<VkImageMemoryBarrier2> images;
    std::vector<VkBufferMemoryBarrier2> buffers;
    void record(VkCommandBuffer cmd) const {
        if (images.empty() && buffers.empty()) return;
        VkDependencyInfo dependency{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        dependency.imageMemoryBarrierCount = static_cast<uint32_t>(images.size());
        dependency.pImageMemoryBarriers = images.data();
        dependency.bufferMemoryBarrierCount = static_cast<uint32_t>(buffers.size());
        dependency.pBufferMemoryBarriers = buffers.data();
        vkCmdPipelineBarrier2(cmd, &dependency);
    }
};

}  // namespace

void RenderGraph::appendBarrier(BarrierSink& sink, const PlannedBarrier& planned, uint32_t physicalIndex) const {
    const PhysicalResource& physical = *physical_[physicalIndex];
    auto& batch = *static_cast<BarrierBatch*>(sink.batch);
    if (physical.isImage) {
        batch.images.push_back(imageBarrier(physical.image->handle(), physical.image->aspect(),
                                            {planned.srcStage, planned.srcAccess, planned.oldLayout},
                                            {planned.dstStage, planned.dstAccess, planned.newLayout}));
    } else {
        VkBufferMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
        barrier.srcStageMask = planned.srcStage;
        barrier.srcAccessMask = planned.srcAccess;
        barrier.dstStageMask = planned.dstStage;
        barrier.dstAccessMask = planned.dstAccess;
        barrier.srcQueueFamilyIndex = barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        barrier.buffer = physical.buffer->handle();
        barrier.size = VK_WHOLE_SIZE;
        batch.buffers.push_back(barrier);
    }
}

void RenderGraph::record(VkCommandBuffer cmd, DescriptorArena& arena, GpuProfiler* profiler, uint32_t frame) {
    if (!compiled_) compile();
    if (profiler) profiler->beginFrame(cmd, frame, passNames());
    for (uint32_t position = 0; position < order_.size(); ++position) {
        PassRecord& pass = *passes_[order_[position]];
        BarrierBatch batch;
        BarrierSink sink{&batch};
        for (size_t b = 0; b < pass.barriers.size(); ++b) appendBarrier(sink, pass.barriers[b], pass.barrierPhysical[b]);
        // A pass's time spans its barriers: their waits and layout changes exist for it. On
        // lavapipe a timestamp right after the barriers (with a raster pass earlier in the
        // frame) read the pass's end, so compute passes showed ~0 ms (docs/render_graph.md).
        if (profiler) profiler->beginPass(cmd, frame, position);
        batch.record(cmd);
        context_.beginLabel(cmd, pass.name);
        PassContext passContext(*this, order_[position], cmd, context_, arena, outputExtent_, frame);
        try {
            if (pass.execute) pass.execute(passContext);
        } catch (const Error& error) {
            throw Error("pass '" + pass.name + "': " + error.what());  // what was recording when a call failed
        }
        if (profiler) profiler->endPass(cmd, frame, position);
        context_.endLabel(cmd);
    }
    BarrierBatch batch;
    BarrierSink sink{&batch};
    for (size_t b = 0; b < finalBarriers_.size(); ++b) appendBarrier(sink, finalBarriers_[b], finalPhysical_[b]);
    batch.record(cmd);
}

void RenderGraph::executeAndWait(GpuProfiler* profiler) {
    if (!compiled_) compile();
    if (!oneShotArena_) oneShotArena_ = std::make_unique<DescriptorArena>(context_);
    oneShotArena_->reset();
    context_.submitAndWait([&](VkCommandBuffer cmd) { record(cmd, *oneShotArena_, profiler, 0); });
    if (profiler) profiler->collect(0);
}

std::vector<std::string> RenderGraph::passNames() const {
    std::vector<std::string> names;
    for (uint32_t p : order_) names.push_back(passes_[p]->name);
    return names;
}

// ------------------------------------------------------------------------------------
// Inspection
// ------------------------------------------------------------------------------------

std::vector<std::string> RenderGraph::culledPasses() const {
    std::vector<std::string> names;
    for (const auto& pass : passes_)
        if (!pass->live) names.push_back(pass->name);
    return names;
}

const Image& RenderGraph::image(const std::string& name) const {
    if (!compiled_) throw Error("render graph: image('" + name + "') before compile()");
    const PhysicalResource& physical = *physical_[resources_[resourceIndex(name)]->physical];
    if (!physical.isImage) throw Error("render graph: '" + name + "' is a buffer");
    if (!physical.image) throw Error("render graph: '" + name + "' is not used by any live pass");
    return *physical.image;
}

const Buffer& RenderGraph::buffer(const std::string& name) const {
    if (!compiled_) throw Error("render graph: buffer('" + name + "') before compile()");
    const PhysicalResource& physical = *physical_[resources_[resourceIndex(name)]->physical];
    if (physical.isImage) throw Error("render graph: '" + name + "' is an image");
    if (!physical.buffer) throw Error("render graph: '" + name + "' is not used by any live pass");
    return *physical.buffer;
}

VkImageLayout RenderGraph::finalLayout(const std::string& name) const {
    const uint32_t p = resources_[resourceIndex(name)]->physical;
    for (size_t b = 0; b < finalBarriers_.size(); ++b)
        if (finalPhysical_[b] == p) return finalBarriers_[b].newLayout;
    throw Error("render graph: '" + name + "' is not an output");
}

bool RenderGraph::sharesMemory(const std::string& a, const std::string& b) const {
    const PhysicalResource& pa = *physical_[resources_[resourceIndex(a)]->physical];
    const PhysicalResource& pb = *physical_[resources_[resourceIndex(b)]->physical];
    if (&pa == &pb) return true;
    return pa.block >= 0 && pa.block == pb.block;
}

void RenderGraph::removePlannedBarrierForTesting(const std::string& passName, const std::string& resource) {
    for (auto& pass : passes_) {
        if (pass->name != passName) continue;
        for (size_t b = 0; b < pass->barriers.size(); ++b)
            if (pass->barriers[b].resource == resource) {
                pass->barriers.erase(pass->barriers.begin() + b);
                pass->barrierPhysical.erase(pass->barrierPhysical.begin() + b);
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
    for (const auto& pass : passes_) {
        dot << "  " << quoted("pass:" + pass->name)
            << " [shape=box, style=" << (pass->live ? "\"rounded,filled\", fillcolor=\"#cfe2ff\"" : "dashed, fontcolor=gray")
            << ", label=" << quoted(pass->name + (pass->live ? "" : "\\n(culled)")) << "];\n";
    }
    for (const auto& resource : resources_) {
        std::string label = resource->name;
        if (resource->isImage) label += std::string("\\n") + formatName(resource->imageDesc.format);
        if (resource->imported) label += "\\n(imported)";
        dot << "  " << quoted("res:" + resource->name) << " [shape=" << (resource->isImage ? "ellipse" : "cylinder")
            << (resource->output ? ", peripheries=2" : "") << ", label=" << quoted(label) << "];\n";
    }
    for (const auto& pass : passes_) {
        for (const Use& use : pass->uses) {
            const std::string style = pass->live ? "" : ", style=dashed, color=gray";
            const std::string resource = quoted("res:" + use.name);
            const std::string node = quoted("pass:" + pass->name);
            if (use.kind == Use::Kind::Read)
                dot << "  " << resource << " -> " << node << " [label=" << quoted(resourceUseName(use.use)) << style << "];\n";
            else if (use.kind == Use::Kind::ModifyInput) {
                dot << "  " << resource << " -> " << node << " [label=" << quoted(resourceUseName(use.use)) << style << "];\n";
                dot << "  " << node << " -> " << quoted("res:" + use.modifyOutput) << " [label=\"modify\"" << style << "];\n";
            } else
                dot << "  " << node << " -> " << resource << " [label=" << quoted(resourceUseName(use.use)) << style << "];\n";
        }
    }
    dot << "}\n";
    return dot.str();
}

// ------------------------------------------------------------------------------------
// PassContext
// ------------------------------------------------------------------------------------

ResourceUse PassContext::declaredUse(const std::string& resource) const {
    for (const auto& use : graph_.passes_[pass_]->uses)
        if (use.name == resource || use.modifyOutput == resource) return use.use;
    throw Error("pass '" + graph_.passes_[pass_]->name + "' did not declare '" + resource + "'");
}

const Image& PassContext::image(const std::string& name) const {
    declaredUse(name);
    return graph_.image(name);
}

void PassContext::requireOutputExtent(const std::string& name, const std::string& who) const {
    const Image& input = image(name);
    if (input.width() != outputExtent_.width || input.height() != outputExtent_.height)
        throw Error(who + ": input '" + name + "' is " + std::to_string(input.width()) + "x" + std::to_string(input.height()) +
                    " but the graph's output extent is " + std::to_string(outputExtent_.width) + "x" +
                    std::to_string(outputExtent_.height));
}

const Buffer& PassContext::buffer(const std::string& name) const {
    declaredUse(name);
    return graph_.buffer(name);
}

DescriptorResource PassContext::storageImage(const std::string& shaderName, const std::string& resource) const {
    const ResourceUse use = declaredUse(resource);
    if (use != ResourceUse::StorageRead && use != ResourceUse::StorageWrite && use != ResourceUse::StorageReadWrite)
        throw Error("pass '" + graph_.passes_[pass_]->name + "' binds '" + resource + "' as a storage image but declared it as " +
                    resourceUseName(use));
    const Image& target = graph_.image(resource);
    return DescriptorResource::storageImage(shaderName, target.view(), target.format());
}

DescriptorResource PassContext::sampledImage(const std::string& shaderName, const std::string& resource,
                                             VkSampler sampler) const {
    const ResourceUse use = declaredUse(resource);
    if (use != ResourceUse::SampledRead)
        throw Error("pass '" + graph_.passes_[pass_]->name + "' samples '" + resource + "' but declared it as " +
                    resourceUseName(use));
    return DescriptorResource::sampledImage(shaderName, graph_.image(resource).view(), sampler);
}

DescriptorResource PassContext::storageBuffer(const std::string& shaderName, const std::string& resource) const {
    const ResourceUse use = declaredUse(resource);
    if (use != ResourceUse::StorageRead && use != ResourceUse::StorageWrite && use != ResourceUse::StorageReadWrite)
        throw Error("pass '" + graph_.passes_[pass_]->name + "' binds '" + resource +
                    "' as a storage buffer but declared it as " + resourceUseName(use));
    return DescriptorResource::buffer(shaderName, graph_.buffer(resource).handle());
}

}  // namespace lw
