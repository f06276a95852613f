#include "lightwarp/render_graph_compiler.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <queue>
#include <set>

#include "lightwarp/error.hpp"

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

namespace {

bool isBufferOnlyUse(ResourceUse use) { return use == ResourceUse::UniformRead || use == ResourceUse::VertexRead; }
bool isImageOnlyUse(ResourceUse use) {
    return use == ResourceUse::SampledRead || use == ResourceUse::ColorAttachment || use == ResourceUse::DepthAttachment;
}
bool isStorageUse(ResourceUse use) {
    return use == ResourceUse::StorageRead || use == ResourceUse::StorageWrite || use == ResourceUse::StorageReadWrite;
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

constexpr VkAccessFlags2 kWriteAccesses = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT |
                                          VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT;

// Where a transient output is left after each frame: ready to be copied out.
constexpr ResourceUse kOutputFinalUse = ResourceUse::TransferRead;

using Kind = UseDeclaration::Kind;

// One compile: the declaration, the device, and the graph being built, stage by stage.
class Compiler {
public:
    Compiler(const GraphDeclaration& declaration, const DeviceSupport& device) : decl_(declaration), device_(device) {}

    CompiledGraph run() {
        graph_.outputExtent = decl_.outputExtent;
        resolveResources();
        buildDependencies();
        orderPasses();
        cullPasses();
        computeLifetimes();
        markPersistent();
        planMemory();
        planBarriers();
        graph_.statistics.declaredPasses = static_cast<uint32_t>(decl_.passes.size());
        graph_.statistics.culledPasses = static_cast<uint32_t>(graph_.culled.size());
        return std::move(graph_);
    }

private:
    const PassDeclaration& pass(uint32_t p) const { return decl_.passes[p]; }

    uint32_t addResource(const std::string& name, int writer, uint32_t p) {
        if (auto it = graph_.resourceByName.find(name); it != graph_.resourceByName.end()) {
            const CompiledResource& existing = graph_.resources[it->second];
            if (existing.writer < 0) throw Error("pass '" + pass(p).name + "' creates '" + name + "', which is imported");
            throw Error("pass '" + pass(p).name + "' creates '" + name + "', which pass '" + pass(existing.writer).name +
                        "' already writes");
        }
        graph_.resourceByName[name] = static_cast<uint32_t>(graph_.resources.size());
        graph_.resources.push_back({name, 0, writer, false});
        return static_cast<uint32_t>(graph_.resources.size() - 1);
    }

    // 1. Names to resources and physical resources; every declaration error. Each stage
    // needs every name the stages before it made.
    void resolveResources() {
        importResources();
        createResources();
        aliasModifyOutputs();
        resolveUses();
        resolveSizes();
        markOutputs();
    }

    // Imports are named before any pass, so that a pass creating an imported name is caught.
    void importResources() {
        for (const ImportDeclaration& import : decl_.imports) {
            if (graph_.resourceByName.count(import.name))
                throw Error("render graph: resource '" + import.name + "' imported twice");
            const uint32_t index = static_cast<uint32_t>(graph_.resources.size());
            graph_.resourceByName[import.name] = index;
            graph_.resources.push_back({import.name, index, -1, false});
            PhysicalResource physical;
            physical.name = import.name;
            physical.isImage = import.isImage;
            physical.import = static_cast<int>(&import - decl_.imports.data());
            physical.image = import.image;
            physical.buffer = import.buffer;
            graph_.physical.push_back(physical);
        }
    }

    // Creations before any use is resolved, so reads may name a resource whose pass is
    // declared later. modify() outputs get a physical resource in aliasModifyOutputs, when
    // their input is known.
    void createResources() {
        for (uint32_t p = 0; p < decl_.passes.size(); ++p) {
            const PassDeclaration& declared = pass(p);
            for (size_t u = 0; u < declared.uses.size(); ++u) {
                checkDeclaredOnce(declared, u);
                const UseDeclaration& use = declared.uses[u];
                if (use.kind == Kind::Create)
                    createTransient(p, use);
                else if (use.kind == Kind::Modify)
                    addResource(use.modifyOutput, static_cast<int>(p), p);
            }
        }
    }

    // A pass names a resource once: two uses of it in one pass would need two states at once.
    void checkDeclaredOnce(const PassDeclaration& declared, size_t u) const {
        const UseDeclaration& use = declared.uses[u];
        for (size_t v = 0; v < u; ++v) {
            const UseDeclaration& other = declared.uses[v];
            const bool clash =
                other.resource == use.resource || other.modifyOutput == use.resource ||
                (use.kind == Kind::Modify && (other.resource == use.modifyOutput || other.modifyOutput == use.modifyOutput));
            if (clash)
                throw Error("pass '" + declared.name + "' declares '" + use.resource + "' twice (" + resourceUseName(other.use) +
                            ", " + resourceUseName(use.use) + ")");
        }
    }

    // A created name is a physical resource of its own, which the graph allocates.
    void createTransient(uint32_t p, const UseDeclaration& use) {
        const uint32_t r = addResource(use.resource, static_cast<int>(p), p);
        PhysicalResource physical;
        physical.name = use.resource;
        if (const auto* image = std::get_if<TransientImageDesc>(&use.created)) {
            physical.image = {0, 0, image->format, 0, image->mipLevels};  // sized by resolveSizes
            if (image->keepContent && image->recomputed)
                throw Error("pass '" + pass(p).name + "' creates '" + use.resource + "' both kept (keepContent) and recomputed");
            physical.recomputed = image->recomputed;
        } else {
            physical.isImage = false;
            physical.buffer = {std::get<TransientBufferDesc>(use.created).size, 0};
            if (physical.buffer.size == 0)
                throw Error("pass '" + pass(p).name + "' creates buffer '" + use.resource + "' of size 0");
        }
        graph_.resources[r].physical = static_cast<uint32_t>(graph_.physical.size());
        graph_.physical.push_back(physical);
    }

    // A modify() output is a new name for its input's memory, so it takes the physical
    // resource at the root of its chain (a chain may be declared in any order). One modifier
    // per input keeps the chain a line.
    void aliasModifyOutputs() {
        std::vector<int> modifier(graph_.resources.size(), -1);
        std::vector<int> modifyInputOf(graph_.resources.size(), -1);
        for (uint32_t p = 0; p < decl_.passes.size(); ++p)
            for (const UseDeclaration& use : pass(p).uses)
                if (use.kind == Kind::Modify) {
                    auto it = graph_.resourceByName.find(use.resource);
                    if (it == graph_.resourceByName.end())
                        throw Error("pass '" + pass(p).name + "' modifies '" + use.resource +
                                    "', which no pass writes and nothing imports");
                    if (modifier[it->second] >= 0)
                        throw Error("passes '" + pass(modifier[it->second]).name + "' and '" + pass(p).name + "' both modify '" +
                                    use.resource + "'");
                    modifier[it->second] = static_cast<int>(p);
                    modifyInputOf[graph_.resourceByName.at(use.modifyOutput)] = static_cast<int>(it->second);
                }
        for (uint32_t r = 0; r < graph_.resources.size(); ++r) {
            uint32_t root = r;
            // A chain longer than there are resources returns to a name of its own: modify(a -> a),
            // or a -> b and b -> a, with nothing that creates or imports the first.
            for (size_t steps = 0; modifyInputOf[root] >= 0; ++steps) {
                if (steps == graph_.resources.size())
                    throw Error("pass '" + pass(modifier[root]).name + "' modifies '" + graph_.resources[root].name +
                                "' in a chain of modify() that loops back to it: nothing creates or imports its first resource");
                root = static_cast<uint32_t>(modifyInputOf[root]);
            }
            graph_.resources[r].physical = graph_.resources[root].physical;
        }
    }

    // Every use to the index of its resource, with its stages, so that no later stage looks
    // up a name; once every name is known, a use can be checked against what it names.
    void resolveUses() {
        graph_.uses.resize(decl_.passes.size());
        for (uint32_t p = 0; p < decl_.passes.size(); ++p)
            for (const UseDeclaration& use : pass(p).uses) graph_.uses[p].push_back(resolveUse(p, use));
    }

    ResolvedUse resolveUse(uint32_t p, const UseDeclaration& use) {
        const PassDeclaration& declared = pass(p);
        auto it = graph_.resourceByName.find(use.resource);
        if (it == graph_.resourceByName.end()) {
            if (use.kind == Kind::Write)
                throw Error("pass '" + declared.name + "' writes '" + use.resource + "', which is neither created nor imported");
            throw Error("pass '" + declared.name + "' reads '" + use.resource + "', which no pass writes and nothing imports");
        }
        const uint32_t r = it->second;
        if (use.kind == Kind::Write) claimWrite(p, r);
        checkUseFits(declared, use, graph_.physical[graph_.resources[r].physical]);
        return {r, use.use, use.stages ? use.stages : defaultStages(use.use, declared.queue)};
    }

    // write() is for imports: it makes the pass the one writer of the name. A created
    // resource already has its writer; an update of it goes through modify().
    void claimWrite(uint32_t p, uint32_t r) {
        CompiledResource& resource = graph_.resources[r];
        if (graph_.physical[resource.physical].transient() || resource.physical != r)
            throw Error("pass '" + pass(p).name + "' writes '" + resource.name + "', which pass '" + pass(resource.writer).name +
                        "' creates (use modify() to update it)");
        if (resource.writer >= 0 && resource.writer != int(p))
            throw Error("passes '" + pass(resource.writer).name + "' and '" + pass(p).name + "' both write '" + resource.name +
                        "'");
        resource.writer = static_cast<int>(p);
    }

    // Uses that cannot apply to the kind, format or import of the resource.
    void checkUseFits(const PassDeclaration& declared, const UseDeclaration& use, const PhysicalResource& physical) const {
        const std::string subject = "pass '" + declared.name + "' uses '" + use.resource + "' as " + resourceUseName(use.use);
        if (use.expects != UseDeclaration::Expects::Any && (use.expects == UseDeclaration::Expects::Image) != physical.isImage)
            throw Error("pass '" + declared.name + "' declares '" + use.resource + "' as " +
                        (physical.isImage ? "a buffer, but it is an image" : "an image, but it is a buffer"));
        if ((physical.isImage && isBufferOnlyUse(use.use)) || (!physical.isImage && isImageOnlyUse(use.use)))
            throw Error(subject + ", but it is " + (physical.isImage ? "an image" : "a buffer"));
        if (!physical.isImage) {
            if (!physical.transient() && (physical.buffer.usage & bufferUsageOf(use.use)) != bufferUsageOf(use.use))
                throw Error("pass '" + declared.name + "' uses imported buffer '" + use.resource + "' as " +
                            resourceUseName(use.use) + ", but it was created without that usage");
            return;
        }
        const VkFormat format = physical.image.format;
        if (use.use == ResourceUse::DepthAttachment && !isDepthFormat(format))
            throw Error(subject + ", but its format " + formatName(format) + " is not a depth format");
        if (use.use == ResourceUse::ColorAttachment && isDepthFormat(format))
            throw Error(subject + ", but its format " + formatName(format) + " is a depth format");
        const VkFormatFeatureFlags features = device_.optimalTilingFeatures(format);
        if (isStorageUse(use.use) && !(features & VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT))
            throw Error(subject + ", but this device has no storage images of format " + formatName(format));
        if (use.use == ResourceUse::SampledRead && !(features & VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT))
            throw Error("pass '" + declared.name + "' samples '" + use.resource + "', but format " + formatName(format) +
                        " cannot be sampled on this device");
        if (!physical.transient() && (physical.image.usage & imageUsageOf(use.use)) != imageUsageOf(use.use))
            throw Error("pass '" + declared.name + "' uses imported image '" + use.resource + "' as " + resourceUseName(use.use) +
                        ", but it was created without that usage");
    }

    // Extents of the created images; one relative to another image follows it, wherever
    // that one is declared.
    void resolveSizes() {
        struct Created {
            const PassDeclaration* pass;
            const ImageSize* size;
        };
        std::vector<std::optional<Created>> created(graph_.physical.size());
        for (const PassDeclaration& declared : decl_.passes)
            for (const UseDeclaration& use : declared.uses)
                if (const auto* image = std::get_if<TransientImageDesc>(&use.created); image && use.kind == Kind::Create)
                    created[graph_.resources[graph_.resourceByName.at(use.resource)].physical] = Created{&declared, &image->size};
        std::vector<int> state(graph_.physical.size(), 0);  // 1: being resolved, 2: resolved
        std::function<Extent(uint32_t)> resolve = [&](uint32_t p) -> Extent {
            PhysicalResource& physical = graph_.physical[p];
            if (!created[p] || state[p] == 2) return {physical.image.width, physical.image.height};
            const Created& c = *created[p];
            const ImageSize& size = *c.size;
            if (state[p] == 1)
                throw Error("pass '" + c.pass->name + "' sizes '" + physical.name + "' through a cycle of relative sizes");
            state[p] = 1;
            Extent extent{size.width, size.height};
            if (size.mode == ImageSize::Mode::RelativeToOutput) {
                extent = {std::max(1u, static_cast<uint32_t>(decl_.outputExtent.width * size.scaleX + 0.5f)),
                          std::max(1u, static_cast<uint32_t>(decl_.outputExtent.height * size.scaleY + 0.5f))};
            } else if (size.mode == ImageSize::Mode::RelativeToResource) {
                auto it = graph_.resourceByName.find(size.resource);
                if (it == graph_.resourceByName.end() || !graph_.physical[graph_.resources[it->second].physical].isImage)
                    throw Error("pass '" + c.pass->name + "' sizes '" + physical.name + "' relative to '" + size.resource +
                                "', which is not an image of the graph");
                const Extent base = resolve(graph_.resources[it->second].physical);
                extent = {std::max(1u, static_cast<uint32_t>(std::ceil(base.width * double(size.scaleX)))),
                          std::max(1u, static_cast<uint32_t>(std::ceil(base.height * double(size.scaleY))))};
            }
            physical.image.width = extent.width;
            physical.image.height = extent.height;
            state[p] = 2;
            return extent;
        };
        for (uint32_t p = 0; p < graph_.physical.size(); ++p) resolve(p);
    }

    // Outputs, once every name is known: an output may be any name, and it keeps its
    // writers alive (cullPasses) and its memory unshared (planMemory).
    void markOutputs() {
        for (const std::string& name : decl_.outputs) {
            auto it = graph_.resourceByName.find(name);
            if (it == graph_.resourceByName.end())
                throw Error("render graph: output '" + name + "' is not a resource of the graph");
            graph_.resources[it->second].output = true;
            graph_.physical[graph_.resources[it->second].physical].output = true;
        }
    }

    // 2. Edges: reader -> writer of what it reads (data), and modifier -> every other
    // reader of its input (ordering only: the modified memory is the input's).
    void buildDependencies() {
        dataDeps_.assign(decl_.passes.size(), {});
        orderDeps_.assign(decl_.passes.size(), {});
        std::vector<std::vector<uint32_t>> readers(graph_.resources.size());
        for (uint32_t p = 0; p < decl_.passes.size(); ++p)
            for (size_t u = 0; u < pass(p).uses.size(); ++u)
                if (pass(p).uses[u].kind == Kind::Read) readers[graph_.uses[p][u].resource].push_back(p);
        for (uint32_t p = 0; p < decl_.passes.size(); ++p) {
            for (size_t u = 0; u < pass(p).uses.size(); ++u) {
                const UseDeclaration& use = pass(p).uses[u];
                if (use.kind == Kind::Create || use.kind == Kind::Write) continue;
                const CompiledResource& resource = graph_.resources[graph_.uses[p][u].resource];
                if (resource.writer >= 0 && resource.writer != int(p)) dataDeps_[p].insert(resource.writer);
                if (use.kind == Kind::Modify)
                    for (uint32_t q : readers[graph_.uses[p][u].resource])
                        if (q != p) orderDeps_[p].insert(q);
            }
            orderDeps_[p].insert(dataDeps_[p].begin(), dataDeps_[p].end());
        }
    }

    // 3. Kahn's algorithm over every pass; ties keep declaration order (stable output).
    void orderPasses() {
        const size_t n = decl_.passes.size();
        std::vector<uint32_t> pending(n, 0);
        std::vector<std::vector<uint32_t>> dependents(n);
        for (uint32_t p = 0; p < n; ++p) {
            pending[p] = static_cast<uint32_t>(orderDeps_[p].size());
            for (uint32_t d : orderDeps_[p]) dependents[d].push_back(p);
        }
        std::priority_queue<uint32_t, std::vector<uint32_t>, std::greater<>> ready;
        for (uint32_t p = 0; p < n; ++p)
            if (pending[p] == 0) ready.push(p);
        while (!ready.empty()) {
            const uint32_t p = ready.top();
            ready.pop();
            order_.push_back(p);
            for (uint32_t next : dependents[p])
                if (--pending[next] == 0) ready.push(next);
        }
        if (order_.size() == n) return;
        // Walk dependencies among the unsorted passes until one repeats: that is a cycle.
        uint32_t at = 0;
        while (pending[at] == 0) ++at;
        std::vector<uint32_t> path;
        std::vector<int> seenAt(n, -1);
        while (seenAt[at] < 0) {
            seenAt[at] = static_cast<int>(path.size());
            path.push_back(at);
            for (uint32_t d : orderDeps_[at])
                if (pending[d] != 0) {
                    at = d;
                    break;
                }
        }
        // The walk followed dependencies; the message follows the data (producer first).
        std::string cycle;
        for (size_t i = path.size(); i-- > size_t(seenAt[at]);) cycle += pass(path[i]).name + " -> ";
        throw Error("render graph: cycle between passes: " + cycle + pass(path.back()).name);
    }

    // 4. Live: the passes an output or a keepAlive() pass needs, through data edges only (an
    // ordering edge alone keeps nothing alive).
    void cullPasses() {
        std::vector<bool> live(decl_.passes.size(), false);
        std::vector<uint32_t> stack;
        for (const CompiledResource& resource : graph_.resources)
            if (resource.output && resource.writer >= 0) stack.push_back(static_cast<uint32_t>(resource.writer));
        for (uint32_t p = 0; p < decl_.passes.size(); ++p)
            if (pass(p).keepAlive) stack.push_back(p);
        if (stack.empty()) throw Error("render graph: no pass writes an output (mark one with markOutput)");
        while (!stack.empty()) {
            const uint32_t p = stack.back();
            stack.pop_back();
            if (live[p]) continue;
            live[p] = true;
            for (uint32_t d : dataDeps_[p]) stack.push_back(d);
        }
        for (uint32_t p = 0; p < decl_.passes.size(); ++p)
            if (!live[p]) graph_.culled.push_back(p);
        std::erase_if(order_, [&](uint32_t p) { return !live[p]; });
        for (uint32_t p : order_) graph_.passes.push_back({pass(p).name, p, {}, 0});
    }

    // 5. First and last position of each physical resource, and everything its uses need.
    void computeLifetimes() {
        for (size_t position = 0; position < order_.size(); ++position) {
            const uint32_t p = order_[position];
            for (size_t u = 0; u < graph_.uses[p].size(); ++u) {
                const ResolvedUse& use = graph_.uses[p][u];
                PhysicalResource& physical = graph_.physical[graph_.resources[use.resource].physical];
                if (pass(p).uses[u].kind != Kind::Read && (physical.writers.empty() || physical.writers.back() != p))
                    physical.writers.push_back(p);
                if (physical.first < 0) physical.first = static_cast<int>(position);
                physical.last = static_cast<int>(position);
                physical.allStages |= use.stages;
                physical.allAccesses |= accessOf(use.use);
                if (physical.transient()) {
                    physical.image.usage |= imageUsageOf(use.use);
                    physical.buffer.usage |= bufferUsageOf(use.use);
                }
            }
        }
        for (PhysicalResource& physical : graph_.physical) {
            if (!physical.output || physical.first < 0) continue;
            physical.last = static_cast<int>(order_.size());  // outputs live past the frame
            if (physical.transient()) {
                physical.image.usage |= imageUsageOf(kOutputFinalUse);
                physical.buffer.usage |= bufferUsageOf(kOutputFinalUse);
                physical.allStages |= defaultStages(kOutputFinalUse, PassQueue::Transfer);
                physical.allAccesses |= accessOf(kOutputFinalUse);
            }
        }
    }

    // 5b. With caching, what a cacheable pass writes and another pass or the application
    // reads outlives the frame (unless it is recomputed: its writers run again when a reader
    // runs, passesToRun), and so does a history (keepContent) always: it is never
    // aliased, and each frame ends in the state the first use of the next one expects (an
    // output's: readable by transfers).
    void markPersistent() {
        // Per physical resource: its first use in the frame, whether a pass other than its
        // writers reads it, and whether it was created as a history (keepContent).
        std::vector<std::optional<ResolvedUse>> firstUse(graph_.physical.size());
        std::vector<bool> readByOther(graph_.physical.size(), false);
        for (const PassDeclaration& declared : decl_.passes)
            for (const UseDeclaration& use : declared.uses)
                if (const auto* image = std::get_if<TransientImageDesc>(&use.created);
                    image && use.kind == Kind::Create && image->keepContent)
                    graph_.physical[graph_.resources[graph_.resourceByName.at(use.resource)].physical].history = true;
        for (uint32_t p : order_)
            for (size_t u = 0; u < pass(p).uses.size(); ++u) {
                const ResolvedUse& use = graph_.uses[p][u];
                const uint32_t i = graph_.resources[use.resource].physical;
                if (!firstUse[i]) firstUse[i] = use;
                const std::vector<uint32_t>& writers = graph_.physical[i].writers;
                if (pass(p).uses[u].kind == Kind::Read && std::find(writers.begin(), writers.end(), p) == writers.end())
                    readByOther[i] = true;
            }
        for (uint32_t i = 0; i < graph_.physical.size(); ++i) {
            PhysicalResource& physical = graph_.physical[i];
            const bool cacheableWriter =
                std::any_of(physical.writers.begin(), physical.writers.end(), [&](uint32_t p) { return pass(p).cacheable; });
            const bool cachedForOthers =
                decl_.caching && cacheableWriter && (physical.output || (readByOther[i] && !physical.recomputed));
            if (!physical.transient() || !firstUse[i] || !(cachedForOthers || physical.history)) continue;
            physical.persistent = true;
            const ResolvedUse& first = *firstUse[i];
            frameStart_[i] = physical.output ? ExternalState{defaultStages(kOutputFinalUse, PassQueue::Transfer),
                                                             accessOf(kOutputFinalUse), layoutOf(kOutputFinalUse)}
                                             : ExternalState{first.stages, accessOf(first.use), layoutOf(first.use)};
            if (!physical.isImage) frameStart_[i].layout = VK_IMAGE_LAYOUT_UNDEFINED;
        }
    }

    // 6. Transients, largest first, each into the first block whose occupants all live at
    // other times. Outputs are read after the frame, maybe while the next one runs: never shared.
    void planMemory() {
        std::vector<uint32_t> transients;
        for (uint32_t i = 0; i < graph_.physical.size(); ++i) {
            PhysicalResource& physical = graph_.physical[i];
            if (!physical.transient() || physical.first < 0) continue;
            physical.requirements = device_.memoryRequirements(physical);
            transients.push_back(i);
        }
        std::stable_sort(transients.begin(), transients.end(), [&](uint32_t a, uint32_t b) {
            return graph_.physical[a].requirements.size > graph_.physical[b].requirements.size;
        });
        for (uint32_t i : transients) {
            PhysicalResource& physical = graph_.physical[i];
            graph_.statistics.transientBytes += physical.requirements.size;
            auto fits = [&](const MemoryBlockPlan& block) {
                const bool keptPastFrame = physical.output || physical.persistent;
                if (keptPastFrame || (block.memoryTypeBits & physical.requirements.memoryTypeBits) == 0) return false;
                return std::all_of(block.occupants.begin(), block.occupants.end(), [&](uint32_t o) {
                    const PhysicalResource& other = graph_.physical[o];
                    return !other.output && !other.persistent && (other.last < physical.first || physical.last < other.first);
                });
            };
            auto block = std::find_if(graph_.blocks.begin(), graph_.blocks.end(), fits);
            if (block == graph_.blocks.end()) block = graph_.blocks.insert(graph_.blocks.end(), MemoryBlockPlan{});
            block->occupants.push_back(i);
            block->size = std::max(block->size, physical.requirements.size);
            block->memoryTypeBits &= physical.requirements.memoryTypeBits;
            physical.block = static_cast<int>(block - graph_.blocks.begin());
        }
        for (const MemoryBlockPlan& block : graph_.blocks) graph_.statistics.allocatedBytes += block.size;
        graph_.statistics.transientResources = static_cast<uint32_t>(transients.size());
        graph_.statistics.memoryBlocks = static_cast<uint32_t>(graph_.blocks.size());
    }

    // 7. Per physical resource, a state walks the ordered uses, then the state the frame
    // must end in. The rule (docs/render_graph.md, "Barriers"): a use gets a barrier
    // exactly when it has a hazard that no earlier barrier of the frame covers.
    struct State {
        bool touched = false;
        VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
        VkPipelineStageFlags2 writeStages = 0;  // the last write (a layout transition counts)
        VkAccessFlags2 writeAccess = 0;
        VkPipelineStageFlags2 readStages = 0;  // reads since the last write
        // Scopes the last write was made visible to, one per barrier since that write.
        std::vector<std::pair<VkPipelineStageFlags2, VkAccessFlags2>> visibleTo;
    };

    // Before the first use in a frame: whatever last touched the same memory (the resource
    // itself in the previous frame, or another transient aliased with it), or an import's
    // initial state, as if it were an access of this frame.
    State stateBeforeFrame(const PhysicalResource& physical) const {
        State state;
        state.touched = true;
        if (!physical.transient()) {
            const ImportDeclaration& import = decl_.imports[physical.import];
            state.layout = physical.isImage ? import.initial.layout : VK_IMAGE_LAYOUT_UNDEFINED;
            if (import.initial.access & kWriteAccesses) {
                state.writeStages = import.initial.stage;
                state.writeAccess = import.initial.access & kWriteAccesses;
            } else {
                state.readStages = import.initial.stage;
            }
            return state;
        }
        if (physical.persistent) {  // the state the previous frame ended in (markPersistent)
            const uint32_t p = static_cast<uint32_t>(&physical - graph_.physical.data());
            state.layout = frameStart_.at(p).layout;
            state.writeStages = physical.allStages;
            state.writeAccess = physical.allAccesses & kWriteAccesses;
            return state;
        }
        // The previous frame may have written in any stage a use of this memory has; the
        // content is not kept (layout UNDEFINED).
        for (uint32_t o : graph_.blocks[physical.block].occupants) {
            state.writeStages |= graph_.physical[o].allStages;
            state.writeAccess |= graph_.physical[o].allAccesses & kWriteAccesses;
        }
        return state;
    }

    std::optional<PlannedBarrier> transition(uint32_t p, State& state, VkPipelineStageFlags2 stages, VkAccessFlags2 access,
                                             VkImageLayout layout) const {
        const PhysicalResource& physical = graph_.physical[p];
        if (!physical.isImage) layout = VK_IMAGE_LAYOUT_UNDEFINED;
        if (!state.touched) state = stateBeforeFrame(physical);
        const bool writes = (access & kWriteAccesses) != 0;
        const bool layoutChange = state.layout != layout;
        PlannedBarrier barrier{physical.name, p, 0, stages, 0, access, state.layout, layout};
        if (writes || layoutChange) {
            // WAW, WAR, or a layout transition (itself a write): wait for the last write and
            // every read since, make that write available.
            const VkPipelineStageFlags2 before = state.writeStages | state.readStages;
            if (before == 0 && !layoutChange) {  // an import nothing touched before
                state = {true, layout, stages, access & kWriteAccesses, 0, {}};
                return std::nullopt;
            }
            barrier.srcStage = before ? before : VK_PIPELINE_STAGE_2_NONE;
            barrier.srcAccess = state.writeAccess;
        } else {
            const bool visible = std::any_of(state.visibleTo.begin(), state.visibleTo.end(), [&](const auto& scope) {
                return (scope.first & stages) == stages && (scope.second & access) == access;
            });
            if (state.writeStages == 0 || visible) {
                state.readStages |= stages;
                return std::nullopt;
            }
            barrier.srcStage = state.writeStages;  // RAW
            barrier.srcAccess = state.writeAccess;
        }
        state.layout = layout;
        if (writes) {
            state.writeStages = stages;
            state.writeAccess = access & kWriteAccesses;
            state.readStages = 0;
            state.visibleTo.clear();  // a write is visible to no one until a barrier says so
            return barrier;
        }
        if (layoutChange) {  // the transition happens in this read's stages
            state.writeStages |= stages;
            state.readStages = 0;
            state.visibleTo.clear();
        }
        state.readStages |= stages;
        state.visibleTo.emplace_back(stages, access);
        return barrier;
    }

    void planBarriers() {
        std::vector<State> states(graph_.physical.size());
        for (CompiledPass& compiled : graph_.passes) {
            for (const ResolvedUse& use : graph_.uses[compiled.declared]) {
                const uint32_t p = graph_.resources[use.resource].physical;
                if (auto barrier = transition(p, states[p], use.stages, accessOf(use.use), layoutOf(use.use)))
                    compiled.barriersBefore.push_back(*barrier);
                const PhysicalResource& physical = graph_.physical[p];
                if (isWriteUse(use.use) && physical.isImage)
                    compiled.largestWrittenPixels =
                        std::max<uint64_t>(compiled.largestWrittenPixels, uint64_t(physical.image.width) * physical.image.height);
            }
            graph_.statistics.barriers += static_cast<uint32_t>(compiled.barriersBefore.size());
        }
        // The state after the frame is one more use: outputs readable by transfers, imports
        // in the state their owner expects (an import with no final state is left as it is).
        for (uint32_t p = 0; p < graph_.physical.size(); ++p) {
            const PhysicalResource& physical = graph_.physical[p];
            if (!states[p].touched) continue;
            ExternalState target;
            if (!physical.transient()) {
                target = decl_.imports[physical.import].final;
                if (target.layout == VK_IMAGE_LAYOUT_UNDEFINED && target.stage == VK_PIPELINE_STAGE_2_NONE) continue;
                if (target.layout == VK_IMAGE_LAYOUT_UNDEFINED) target.layout = states[p].layout;
            } else if (physical.persistent) {
                if (!physical.isImage) continue;  // the next frame's first use waits for every stage anyway
                target = frameStart_.at(p);
            } else if (physical.output) {
                target = {defaultStages(kOutputFinalUse, PassQueue::Transfer), accessOf(kOutputFinalUse),
                          layoutOf(kOutputFinalUse)};
            } else {
                continue;
            }
            if (auto barrier = transition(p, states[p], target.stage, target.access, target.layout))
                graph_.finalBarriers.push_back(*barrier);
        }
        for (uint32_t p = 0; p < graph_.physical.size(); ++p)
            if (states[p].touched && graph_.physical[p].isImage) graph_.physical[p].layoutAfterFrame = states[p].layout;
        graph_.statistics.barriers += static_cast<uint32_t>(graph_.finalBarriers.size());
        for (const auto& [p, start] : frameStart_) {
            const PhysicalResource& physical = graph_.physical[p];
            if (physical.isImage)
                graph_.persistentPrologue.push_back({physical.name, p, VK_PIPELINE_STAGE_2_NONE, physical.allStages, 0,
                                                     physical.allAccesses, VK_IMAGE_LAYOUT_UNDEFINED, start.layout});
        }
    }

    const GraphDeclaration& decl_;
    const DeviceSupport& device_;
    CompiledGraph graph_;
    std::vector<std::set<uint32_t>> dataDeps_, orderDeps_;
    std::vector<uint32_t> order_;                   // declared indices, execution order (live only after cullPasses)
    std::map<uint32_t, ExternalState> frameStart_;  // per persistent physical resource
};

}  // namespace

uint32_t CompiledGraph::resource(const std::string& name) const {
    auto it = resourceByName.find(name);
    if (it == resourceByName.end()) throw Error("render graph: unknown resource '" + name + "'");
    return it->second;
}

CompiledGraph compileGraph(const GraphDeclaration& declaration, const DeviceSupport& device) {
    return Compiler(declaration, device).run();
}

std::vector<bool> passesToRun(const GraphDeclaration& declaration, const CompiledGraph& plan,
                              const std::vector<bool>& inputsChanged) {
    std::vector<bool> runs(declaration.passes.size(), false);
    for (const CompiledPass& pass : plan.passes) runs[pass.declared] = !declaration.caching || inputsChanged.at(pass.declared);
    if (!declaration.caching) return runs;
    // Until nothing changes: a chain's first writer may be told to run by a later one.
    for (bool grew = true; grew;) {
        grew = false;
        for (const CompiledPass& pass : plan.passes) {
            const uint32_t p = pass.declared;
            for (size_t u = 0; u < plan.uses[p].size() && !runs[p]; ++u) {
                const CompiledResource& resource = plan.resources[plan.uses[p][u].resource];
                const bool reads = declaration.passes[p].uses[u].kind == UseDeclaration::Kind::Read ||
                                   declaration.passes[p].uses[u].kind == UseDeclaration::Kind::Modify;
                const bool changedInput =
                    reads && (!plan.physical[resource.physical].transient() || (resource.writer >= 0 && runs[resource.writer]));
                const std::vector<uint32_t>& others = plan.physical[resource.physical].writers;
                const bool chainRuns = std::any_of(others.begin(), others.end(), [&](uint32_t w) { return runs[w]; });
                if (changedInput || chainRuns) runs[p] = grew = true;
            }
            // A running pass's recomputed input is not kept: its writer makes it again (and its
            // chain's other writers then run by the rule above).
            if (!runs[p]) continue;
            for (size_t u = 0; u < plan.uses[p].size(); ++u) {
                const CompiledResource& resource = plan.resources[plan.uses[p][u].resource];
                const PhysicalResource& physical = plan.physical[resource.physical];
                const bool reads = declaration.passes[p].uses[u].kind != UseDeclaration::Kind::Create;
                if (reads && physical.transient() && !physical.persistent && resource.writer >= 0 && !runs[resource.writer])
                    runs[resource.writer] = grew = true;
            }
        }
    }
    return runs;
}

}  // namespace lw
