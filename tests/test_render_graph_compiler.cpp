// The render graph compiler on the CPU: thousands of random graphs (compute, raster and
// transfer passes; imported and transient images and buffers; modify() chains; unused
// branches), each checked against a brute-force oracle written from the Vulkan rules, not
// from the compiler: every hazard between accesses is covered by a barrier with the right
// stages, accesses and layouts, no barrier exists without an uncovered hazard
// (docs/render_graph.md, "Barriers"), memory is shared only by resources whose lifetimes
// do not overlap, the order respects every dependency, and exactly the passes no output
// needs are culled. Plus the declaration errors a random graph cannot hit.
#include <algorithm>
#include <map>
#include <optional>
#include <random>
#include <set>

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include "lightwarp/error.hpp"
#include "lightwarp/render_graph_compiler.hpp"
#include "test_seed.hpp"

namespace lw {
namespace {

using Kind = UseDeclaration::Kind;
using Stages = VkPipelineStageFlags2;
using Access = VkAccessFlags2;

// --- the oracle's own tables (Vulkan's meaning of each use) --------------------------------

constexpr Access kWrites = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT |
                           VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT;

struct Meaning {
    Access access;
    VkImageLayout layout;
    Stages stages;  // when the pass names none; 0: the queue's shader stages
};

Meaning meaning(ResourceUse use) {
    using U = ResourceUse;
    switch (use) {
        case U::SampledRead: return {VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, 0};
        case U::StorageRead: return {VK_ACCESS_2_SHADER_STORAGE_READ_BIT, VK_IMAGE_LAYOUT_GENERAL, 0};
        case U::StorageWrite: return {VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL, 0};
        case U::StorageReadWrite:
            return {VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL, 0};
        case U::ColorAttachment:
            return {VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                    VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT};
        case U::DepthAttachment:
            return {VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                    VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                    VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT};
        case U::TransferRead:
            return {VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT};
        case U::TransferWrite:
            return {VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT};
        case U::UniformRead: return {VK_ACCESS_2_UNIFORM_READ_BIT, VK_IMAGE_LAYOUT_UNDEFINED, 0};
        case U::VertexRead:
            return {VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_2_INDEX_READ_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                    VK_PIPELINE_STAGE_2_VERTEX_INPUT_BIT};
    }
    return {};
}

Stages stagesOf(const UseDeclaration& use, PassQueue queue) {
    if (use.stages) return use.stages;
    if (Stages fixed = meaning(use.use).stages) return fixed;
    switch (queue) {
        case PassQueue::Graphics: return VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
        case PassQueue::Transfer: return VK_PIPELINE_STAGE_2_COPY_BIT;
        default: return VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
    }
}

bool contains(uint64_t set, uint64_t subset) { return (set & subset) == subset; }

// --- a fake device --------------------------------------------------------------------------

constexpr VkFormat kFormats[] = {VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R8G8B8A8_UNORM,
                                 VK_FORMAT_D32_SFLOAT};

VkFormatFeatureFlags fakeFeatures(VkFormat format) {
    const VkFormatFeatureFlags sampled = VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT;
    switch (format) {
        case VK_FORMAT_R32G32B32A32_SFLOAT:
        case VK_FORMAT_R16G16B16A16_SFLOAT:
            return sampled | VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT | VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT;
        case VK_FORMAT_R8G8B8A8_UNORM: return sampled | VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT;  // no storage
        case VK_FORMAT_D32_SFLOAT: return sampled | VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT;
        default: return 0;
    }
}
bool hasStorage(VkFormat f) { return fakeFeatures(f) & VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT; }
bool isDepth(VkFormat f) { return f == VK_FORMAT_D32_SFLOAT; }

// Sizes from the description; depth images and buffers live in memory types that only
// partly overlap the color images', so some pairs can never share a block.
VkMemoryRequirements fakeRequirements(const PhysicalResource& physical) {
    auto aligned = [](VkDeviceSize size) { return (size + 255) / 256 * 256; };
    if (!physical.isImage) return {aligned(physical.buffer.size), 256, 0b101};
    const VkDeviceSize texel = physical.image.format == VK_FORMAT_R32G32B32A32_SFLOAT   ? 16
                               : physical.image.format == VK_FORMAT_R16G16B16A16_SFLOAT ? 8
                                                                                        : 4;
    const VkDeviceSize base = VkDeviceSize(physical.image.width) * physical.image.height * texel;
    return {aligned(base + base * (physical.image.mipLevels - 1) / 3), 256, isDepth(physical.image.format) ? 0b010u : 0b011u};
}

DeviceSupport fakeDevice() { return {fakeFeatures, fakeRequirements}; }

// --- random graphs --------------------------------------------------------------------------

struct Available {
    std::string name;
    bool isImage;
    VkFormat format;
    bool imported;
    bool consumed = false;      // modified: only the new name may be read
    bool untouched = true;      // an import no pass used yet: may still be written
    bool writtenByPass = true;  // imports: only once a pass writes them
};

class RandomGraph {
public:
    explicit RandomGraph(uint32_t seed) : random_(seed) {}

    GraphDeclaration make() {
        GraphDeclaration graph;
        graph.outputExtent = {pick(1u, 64u), pick(1u, 64u)};
        const uint32_t imports = pick(0u, 3u);
        for (uint32_t i = 0; i < imports; ++i) graph.imports.push_back(makeImport(i));
        const uint32_t passes = pick(1u, 14u);
        for (uint32_t p = 0; p < passes; ++p) graph.passes.push_back(makePass(p));
        // Outputs: a few current names, some of them written by a pass.
        std::vector<std::string> candidates;
        for (const Available& a : available_)
            if (!a.consumed && (!a.imported || chance(0.3))) candidates.push_back(a.name);
        std::shuffle(candidates.begin(), candidates.end(), random_);
        candidates.resize(std::min<size_t>(candidates.size(), pick(1u, 3u)));
        graph.outputs = candidates;
        const bool written = std::any_of(candidates.begin(), candidates.end(), [&](const std::string& name) {
            return std::any_of(available_.begin(), available_.end(),
                               [&](const Available& a) { return a.name == name && a.writtenByPass; });
        });
        if (!written || chance(0.1)) graph.passes.back().keepAlive = true;
        // Declaration order is not execution order.
        std::shuffle(graph.passes.begin(), graph.passes.end(), random_);
        return graph;
    }

private:
    uint32_t pick(uint32_t lo, uint32_t hi) { return std::uniform_int_distribution<uint32_t>(lo, hi)(random_); }
    bool chance(double p) { return std::bernoulli_distribution(p)(random_); }
    template <class T>
    const T& oneOf(const std::vector<T>& values) {
        return values[pick(0, static_cast<uint32_t>(values.size() - 1))];
    }

    ExternalState randomState(bool isImage) {
        const std::vector<ExternalState> states = {
            {VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED},
            {VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
             VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
            {VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
             VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_SHADER_STORAGE_READ_BIT, VK_IMAGE_LAYOUT_GENERAL},
            {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL},
            {VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_UNDEFINED},
        };
        ExternalState state = oneOf(states);
        if (!isImage) state.layout = VK_IMAGE_LAYOUT_UNDEFINED;
        return state;
    }

    ImportDeclaration makeImport(uint32_t index) {
        ImportDeclaration import;
        import.name = "import" + std::to_string(index);
        import.isImage = chance(0.6);
        const VkFormat format = oneOf(std::vector<VkFormat>(std::begin(kFormats), std::end(kFormats)));
        import.image = {pick(1, 64), pick(1, 64), format, ~0u, 1};
        import.buffer = {VkDeviceSize(pick(4, 1 << 20)), ~0u};
        import.initial = randomState(import.isImage);
        import.final = randomState(import.isImage);
        available_.push_back({import.name, import.isImage, format, true, false, true, false});
        return import;
    }

    Stages maybeStages(Stages fallback) {
        if (!chance(0.25)) return 0;
        const std::vector<Stages> options = {VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                                             VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                                             VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT};
        return chance(0.5) ? oneOf(options) : fallback;
    }

    // A write use that fits the resource; nullopt if none does.
    std::optional<ResourceUse> writeUse(bool isImage, VkFormat format, bool readModifyWrite) {
        std::vector<ResourceUse> uses{ResourceUse::TransferWrite};
        if (!isImage || hasStorage(format))
            uses.push_back(readModifyWrite ? ResourceUse::StorageReadWrite : ResourceUse::StorageWrite);
        if (isImage && isDepth(format)) uses.push_back(ResourceUse::DepthAttachment);
        if (isImage && !isDepth(format)) uses.push_back(ResourceUse::ColorAttachment);
        return oneOf(uses);
    }

    ResourceUse readUse(bool isImage, VkFormat format) {
        std::vector<ResourceUse> uses{ResourceUse::TransferRead};
        if (isImage) uses.push_back(ResourceUse::SampledRead);
        if (!isImage || hasStorage(format)) uses.push_back(ResourceUse::StorageRead);
        if (!isImage) {
            uses.push_back(ResourceUse::UniformRead);
            uses.push_back(ResourceUse::VertexRead);
        }
        return oneOf(uses);
    }

    PassDeclaration makePass(uint32_t index) {
        PassDeclaration pass;
        pass.name = "pass" + std::to_string(index);
        pass.queue = oneOf(std::vector<PassQueue>{PassQueue::Compute, PassQueue::Graphics, PassQueue::Transfer});
        std::set<std::string> used;
        std::vector<Available> produced;
        auto candidate = [&](auto&& accept) -> Available* {
            std::vector<Available*> options;
            for (Available& a : available_)
                if (!a.consumed && !used.count(a.name) && accept(a)) options.push_back(&a);
            return options.empty() ? nullptr : options[pick(0, static_cast<uint32_t>(options.size() - 1))];
        };
        // An import's content written by a pass (before anything reads it).
        if (chance(0.15))
            if (Available* target = candidate([](const Available& a) { return a.imported && a.untouched; })) {
                const ResourceUse use = *writeUse(target->isImage, target->format, false);
                pass.uses.push_back({Kind::Write, target->name, {}, use, maybeStages(stagesOf({.use = use}, pass.queue)), {}});
                used.insert(target->name);
                target->untouched = false;
                target->writtenByPass = true;
            }
        const uint32_t reads = pick(0, 3);
        for (uint32_t r = 0; r < reads; ++r)
            if (Available* source = candidate([](const Available&) { return true; })) {
                const ResourceUse use = readUse(source->isImage, source->format);
                pass.uses.push_back({Kind::Read, source->name, {}, use, maybeStages(0), {}});
                used.insert(source->name);
                source->untouched = false;
            }
        // Read-modify-write: the old name is consumed, the new one takes its place.
        if (chance(0.3))
            if (Available* target = candidate([](const Available&) { return true; })) {
                const ResourceUse use = *writeUse(target->isImage, target->format, true);
                const std::string output = pass.name + ".modified";
                pass.uses.push_back({Kind::Modify, target->name, output, use, maybeStages(0), {}});
                used.insert(target->name);
                target->consumed = true;
                target->untouched = false;
                produced.push_back({output, target->isImage, target->format, false});
            }
        const uint32_t creates = pass.uses.empty() ? pick(1, 2) : pick(0, 2);
        for (uint32_t c = 0; c < creates; ++c) {
            const std::string name = pass.name + ".out" + std::to_string(c);
            if (chance(0.7)) {
                const VkFormat format = oneOf(std::vector<VkFormat>(std::begin(kFormats), std::end(kFormats)));
                TransientImageDesc desc{
                    chance(0.5) ? ImageSize::relative(chance(0.5) ? 1.0f : 0.5f) : ImageSize::absolute(pick(1, 32), pick(1, 32)),
                    format, pick(1, 3)};
                if (Available* base = chance(0.2) ? candidate([](const Available& a) { return a.isImage; }) : nullptr)
                    desc.size = ImageSize::relativeTo(base->name, 0.5f);
                pass.uses.push_back({Kind::Create, name, {}, *writeUse(true, format, false), maybeStages(0), desc});
                produced.push_back({name, true, format, false});
            } else {
                // Now and then a buffer of 4 GiB or more: the size must stay 64-bit.
                const VkDeviceSize size = chance(0.1) ? (VkDeviceSize(5) << 30) + pick(1, 4096) : pick(4, 1 << 16);
                pass.uses.push_back({Kind::Create,
                                     name,
                                     {},
                                     *writeUse(false, VK_FORMAT_UNDEFINED, false),
                                     maybeStages(0),
                                     TransientBufferDesc{size}});
                produced.push_back({name, false, VK_FORMAT_UNDEFINED, false});
            }
        }
        pass.keepAlive = chance(0.05);
        available_.insert(available_.end(), produced.begin(), produced.end());
        return pass;
    }

    std::mt19937 random_;
    std::vector<Available> available_;
};

// --- the oracle ---------------------------------------------------------------------------------

struct Touch {
    Stages stages;
    Access access;
    VkImageLayout layout;
    const PlannedBarrier* barrier;  // the one planned before it for this resource, if any
};

class Oracle {
public:
    Oracle(const GraphDeclaration& d, const CompiledGraph& g) : decl_(d), graph_(g) {}

    void check() {
        indexNames();
        checkCulling();
        if (::testing::Test::HasFailure()) return;
        checkOrder();
        checkPhysical();
        if (::testing::Test::HasFailure()) return;
        checkLifetimesAndMemory();
        checkBarriers();
    }

private:
    // Who writes each name, what each name's memory is (the root of its modify() chain).
    void indexNames() {
        for (const ImportDeclaration& import : decl_.imports) root_[import.name] = import.name;
        for (uint32_t p = 0; p < decl_.passes.size(); ++p)
            for (const UseDeclaration& use : decl_.passes[p].uses) {
                if (use.kind == Kind::Create || use.kind == Kind::Write) writer_[use.resource] = p;
                if (use.kind == Kind::Create) root_[use.resource] = use.resource;
                if (use.kind == Kind::Modify) {
                    writer_[use.modifyOutput] = p;
                    modifier_[use.resource] = p;
                    modifyInput_[use.modifyOutput] = use.resource;
                }
            }
        for (auto& [name, input] : modifyInput_) {
            std::string at = name;
            while (modifyInput_.count(at)) at = modifyInput_.at(at);
            root_[name] = root_.at(at);
        }
    }

    void checkCulling() {
        std::set<uint32_t> needed;
        std::vector<uint32_t> stack;
        for (const std::string& output : decl_.outputs)
            if (writer_.count(output)) stack.push_back(writer_.at(output));
        for (uint32_t p = 0; p < decl_.passes.size(); ++p)
            if (decl_.passes[p].keepAlive) stack.push_back(p);
        while (!stack.empty()) {
            const uint32_t p = stack.back();
            stack.pop_back();
            if (!needed.insert(p).second) continue;
            for (const UseDeclaration& use : decl_.passes[p].uses)
                if ((use.kind == Kind::Read || use.kind == Kind::Modify) && writer_.count(use.resource))
                    stack.push_back(writer_.at(use.resource));
        }
        std::set<uint32_t> culled(graph_.culled.begin(), graph_.culled.end());
        for (uint32_t p = 0; p < decl_.passes.size(); ++p)
            EXPECT_EQ(culled.count(p), needed.count(p) ? 0u : 1u)
                << "pass '" << decl_.passes[p].name << "' is " << (needed.count(p) ? "needed" : "not needed");
        std::set<uint32_t> live;
        for (const CompiledPass& pass : graph_.passes) {
            EXPECT_TRUE(live.insert(pass.declared).second) << pass.name << " twice";
            EXPECT_EQ(pass.name, decl_.passes[pass.declared].name);
            position_[pass.declared] = static_cast<int>(&pass - graph_.passes.data());
        }
        EXPECT_EQ(live, needed);
    }

    void checkOrder() {
        for (auto [p, at] : position_)
            for (const UseDeclaration& use : decl_.passes[p].uses) {
                if (use.kind != Kind::Read && use.kind != Kind::Modify) continue;
                if (writer_.count(use.resource)) {
                    EXPECT_LT(position_.at(writer_.at(use.resource)), at) << "RAW on " << use.resource;
                }
                if (use.kind == Kind::Read && modifier_.count(use.resource) && position_.count(modifier_.at(use.resource))) {
                    EXPECT_LT(at, position_.at(modifier_.at(use.resource))) << "WAR on " << use.resource;
                }
            }
    }

    void checkPhysical() {
        for (const auto& [name, root] : root_) {
            const PhysicalResource& physical = graph_.physicalOf(name);
            EXPECT_EQ(physical.name, root) << name;
            physicalOfRoot_[root] = graph_.resources[graph_.resource(name)].physical;
        }
        EXPECT_EQ(physicalOfRoot_.size(), graph_.physical.size());
    }

    // The live accesses of each physical resource, in execution order.
    std::map<uint32_t, std::vector<Touch>> accesses() const {
        std::map<uint32_t, std::vector<Touch>> result;
        for (const CompiledPass& pass : graph_.passes) {
            const PassDeclaration& declared = decl_.passes[pass.declared];
            for (const UseDeclaration& use : declared.uses) {
                const uint32_t p = physicalOfRoot_.at(root_.at(use.resource));
                const PlannedBarrier* barrier = nullptr;
                for (const PlannedBarrier& b : pass.barriersBefore)
                    if (b.physical == p) {
                        EXPECT_EQ(barrier, nullptr) << "two barriers for " << b.resource << " before " << pass.name;
                        barrier = &b;
                    }
                result[p].push_back({stagesOf(use, declared.queue), meaning(use.use).access, meaning(use.use).layout, barrier});
            }
        }
        return result;
    }

    void checkLifetimesAndMemory() {
        const auto uses = accesses();
        std::set<std::string> outputs;
        for (const std::string& o : decl_.outputs) outputs.insert(root_.at(o));
        const int frameEnd = static_cast<int>(graph_.passes.size());
        // First and last position from the passes' declarations.
        std::map<uint32_t, std::pair<int, int>> lifetime;
        for (const CompiledPass& pass : graph_.passes)
            for (const UseDeclaration& use : decl_.passes[pass.declared].uses) {
                const uint32_t p = physicalOfRoot_.at(root_.at(use.resource));
                const int at = static_cast<int>(&pass - graph_.passes.data());
                auto [it, fresh] = lifetime.try_emplace(p, at, at);
                it->second.second = at;
            }
        for (uint32_t p = 0; p < graph_.physical.size(); ++p) {
            const PhysicalResource& physical = graph_.physical[p];
            if (!lifetime.count(p)) {
                EXPECT_EQ(physical.first, -1) << physical.name;
                EXPECT_EQ(physical.block, -1) << physical.name << " is unused but has memory";
                continue;
            }
            auto [first, last] = lifetime.at(p);
            if (outputs.count(physical.name)) last = frameEnd;
            EXPECT_EQ(physical.first, first) << physical.name;
            EXPECT_EQ(physical.last, last) << physical.name;
            EXPECT_EQ(physical.block >= 0, physical.transient()) << physical.name;
        }
        for (const MemoryBlockPlan& block : graph_.blocks) {
            EXPECT_NE(block.memoryTypeBits, 0u);
            for (uint32_t a : block.occupants) {
                const PhysicalResource& pa = graph_.physical[a];
                const VkMemoryRequirements need = fakeRequirements(pa);
                EXPECT_GE(block.size, need.size) << pa.name;
                EXPECT_TRUE(contains(need.memoryTypeBits, block.memoryTypeBits)) << pa.name;
                EXPECT_EQ(&block - graph_.blocks.data(), pa.block) << pa.name;
                for (uint32_t b : block.occupants) {
                    if (a >= b) continue;
                    const auto [fa, la] = std::pair(graph_.physical[a].first, graph_.physical[a].last);
                    const auto [fb, lb] = std::pair(graph_.physical[b].first, graph_.physical[b].last);
                    EXPECT_TRUE(la < fb || lb < fa)
                        << pa.name << " and " << graph_.physical[b].name << " overlap yet share memory";
                    EXPECT_FALSE(outputs.count(pa.name) || outputs.count(graph_.physical[b].name))
                        << "an output shares memory: " << pa.name << ", " << graph_.physical[b].name;
                }
            }
        }
        // Sizes as declared: 64-bit buffers are not truncated.
        for (const PassDeclaration& pass : decl_.passes)
            for (const UseDeclaration& use : pass.uses)
                if (use.kind == Kind::Create)
                    if (const auto* buffer = std::get_if<TransientBufferDesc>(&use.created)) {
                        EXPECT_EQ(graph_.physicalOf(use.resource).buffer.size, buffer->size) << use.resource;
                    }
    }

    // Replays each resource's accesses; a layout transition is a write in the stages of the
    // barrier that makes it.
    void checkBarriers() {
        auto all = accesses();
        std::set<std::string> outputs;
        for (const std::string& o : decl_.outputs) outputs.insert(root_.at(o));
        // Every stage and write any access of a block's occupants has (previous frame / aliasing).
        std::map<int, std::pair<Stages, Access>> blockScope;
        for (auto& [p, list] : all) {
            const PhysicalResource& physical = graph_.physical[p];
            if (!physical.transient()) continue;
            auto& scope = blockScope[physical.block];
            for (const Touch& a : list) {
                scope.first |= a.stages;
                scope.second |= a.access & kWrites;
            }
            if (outputs.count(physical.name)) scope.first |= VK_PIPELINE_STAGE_2_COPY_BIT;
        }
        size_t seen = 0;
        for (auto& [p, list] : all) {
            const PhysicalResource& physical = graph_.physical[p];
            SCOPED_TRACE("resource " + physical.name);
            struct Event {
                Stages stages;
                Access access;
            };
            std::optional<Event> lastWrite;
            std::vector<Event> reads;
            std::vector<const PlannedBarrier*> visible;
            VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
            if (physical.transient()) {
                lastWrite = Event{blockScope.at(physical.block).first, blockScope.at(physical.block).second};
            } else {
                const ExternalState& initial = decl_.imports[physical.import].initial;
                if (physical.isImage) layout = initial.layout;
                if (initial.access & kWrites)
                    lastWrite = Event{initial.stage, initial.access & kWrites};
                else if (initial.stage != VK_PIPELINE_STAGE_2_NONE)
                    reads.push_back({initial.stage, initial.access});
            }
            // The state after the frame is one more access.
            const PlannedBarrier* finalBarrier = nullptr;
            for (const PlannedBarrier& b : graph_.finalBarriers)
                if (b.physical == p) {
                    EXPECT_EQ(finalBarrier, nullptr) << "two final barriers";
                    finalBarrier = &b;
                }
            std::optional<ExternalState> end;
            if (!physical.transient()) {
                const ExternalState& final = decl_.imports[physical.import].final;
                if (final.stage != VK_PIPELINE_STAGE_2_NONE || final.layout != VK_IMAGE_LAYOUT_UNDEFINED) end = final;
            } else if (outputs.count(physical.name)) {
                end = ExternalState{VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                                    VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL};
            }
            if (end)
                list.push_back({end->stage, end->access, end->layout, finalBarrier});
            else
                EXPECT_EQ(finalBarrier, nullptr) << "a final barrier for a resource with no final state";

            for (size_t i = 0; i < list.size(); ++i) {
                const Touch& a = list[i];
                const PlannedBarrier* b = a.barrier;
                SCOPED_TRACE("access " + std::to_string(i) + (end && i + 1 == list.size() ? " (after the frame)" : ""));
                seen += b ? 1 : 0;
                VkImageLayout needed = physical.isImage ? a.layout : VK_IMAGE_LAYOUT_UNDEFINED;
                if (end && i + 1 == list.size() && needed == VK_IMAGE_LAYOUT_UNDEFINED) needed = layout;
                const bool transition = layout != needed;
                const bool writes = (a.access & kWrites) != 0;
                if (b) {
                    EXPECT_EQ(b->oldLayout, layout);
                    EXPECT_EQ(b->newLayout, needed);
                    EXPECT_EQ(b->resource, physical.name);
                }
                auto expectCovers = [&](Stages before, Access written) {
                    ASSERT_NE(b, nullptr) << "hazard without a barrier";
                    EXPECT_TRUE(contains(b->srcStage, before)) << std::hex << b->srcStage << " does not wait for " << before;
                    EXPECT_TRUE(contains(b->srcAccess, written))
                        << std::hex << b->srcAccess << " does not make " << written << " available";
                    EXPECT_TRUE(contains(b->dstStage, a.stages));
                    EXPECT_TRUE(contains(b->dstAccess, a.access));
                };
                if (writes || transition) {
                    Stages before = lastWrite ? lastWrite->stages : 0;
                    for (const Event& r : reads) before |= r.stages;
                    if (!lastWrite && reads.empty() && !transition) {
                        EXPECT_EQ(b, nullptr) << "barrier without a hazard (first access of an untouched import)";
                    } else {
                        expectCovers(before, lastWrite ? lastWrite->access : 0);
                    }
                    if (transition && b) {
                        lastWrite = Event{b->dstStage, 0};
                        reads.clear();
                        visible = {b};
                    }
                    if (writes) {
                        lastWrite = Event{a.stages, a.access & kWrites};
                        reads.clear();
                        visible.clear();
                    } else {
                        reads.push_back({a.stages, a.access});
                    }
                } else {
                    const bool covered = std::any_of(visible.begin(), visible.end(), [&](const PlannedBarrier* v) {
                        return contains(v->dstStage, a.stages) && contains(v->dstAccess, a.access);
                    });
                    if (!lastWrite || covered) {
                        EXPECT_EQ(b, nullptr) << "barrier without an uncovered hazard (read after "
                                              << (lastWrite ? "a write already visible to it" : "no write") << ")";
                    } else {
                        expectCovers(lastWrite->stages, lastWrite->access);
                        visible.push_back(b);
                    }
                    reads.push_back({a.stages, a.access});
                }
                if (b) layout = b->newLayout;
            }
            if (physical.isImage) {
                EXPECT_EQ(physical.layoutAfterFrame, layout);
            }
        }
        size_t planned = graph_.finalBarriers.size();
        for (const CompiledPass& pass : graph_.passes) planned += pass.barriersBefore.size();
        EXPECT_EQ(seen, planned) << "barriers for resources the pass does not use";
    }

    const GraphDeclaration& decl_;
    const CompiledGraph& graph_;
    std::map<std::string, uint32_t> writer_, modifier_;
    std::map<std::string, std::string> modifyInput_, root_;
    std::map<std::string, uint32_t> physicalOfRoot_;
    std::map<uint32_t, int> position_;
};

void checkRandomGraph(uint32_t seed) {
    SCOPED_TRACE("random graph seed " + std::to_string(seed) + " (replay: LIGHTWARP_GRAPH_SEED=" + std::to_string(seed) + ")");
    const GraphDeclaration declaration = RandomGraph(seed).make();
    CompiledGraph compiled;
    try {
        compiled = compileGraph(declaration, fakeDevice());
    } catch (const Error& error) {
        FAIL() << "compile failed: " << error.what();
    }
    Oracle(declaration, compiled).check();
}

TEST(RenderGraphCompiler, ThousandsOfRandomGraphsMatchTheOracle) {
    if (const char* replay = std::getenv("LIGHTWARP_GRAPH_SEED")) {
        checkRandomGraph(static_cast<uint32_t>(std::strtoul(replay, nullptr, 10)));
        return;
    }
    for (uint32_t seed = 1; seed <= 4000 && !HasFailure(); ++seed) checkRandomGraph(seed);
    // And 500 more from the test's seed (fresh ones with LIGHTWARP_TEST_SEED=random).
    const uint32_t first = test::testSeed();
    std::printf("random graph seeds %u..%u\n", first, first + 499);
    for (uint32_t i = 0; i < 500 && !HasFailure(); ++i) checkRandomGraph(first + i);
}

// The oracle must be able to fail: a compiled graph with one barrier removed, or one
// barrier added, is rejected.
TEST(RenderGraphCompiler, TheOracleRejectsAMissingOrASuperfluousBarrier) {
    for (uint32_t seed = 1; seed <= 50; ++seed) {
        const GraphDeclaration declaration = RandomGraph(seed).make();
        CompiledGraph compiled = compileGraph(declaration, fakeDevice());
        auto it = std::find_if(compiled.passes.begin(), compiled.passes.end(),
                               [](const CompiledPass& p) { return !p.barriersBefore.empty(); });
        if (it == compiled.passes.end()) continue;
        CompiledGraph missing = compiled;
        missing.passes[it - compiled.passes.begin()].barriersBefore.pop_back();
        CompiledGraph extra = compiled;
        PlannedBarrier copy = it->barriersBefore.back();
        copy.oldLayout = copy.newLayout;  // a no-op duplicate later in the frame
        extra.passes.back().barriersBefore.push_back(copy);
        for (CompiledGraph* broken : {&missing, &extra}) {
            ::testing::TestPartResultArray failures;
            {
                ::testing::ScopedFakeTestPartResultReporter reporter(
                    ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &failures);
                Oracle(declaration, *broken).check();
            }
            EXPECT_GT(failures.size(), 0) << "seed " << seed << ": the oracle accepted a "
                                          << (broken == &missing ? "missing" : "superfluous") << " barrier";
        }
    }
}

// --- what random valid graphs do not reach -------------------------------------------------------

PassDeclaration computePass(std::string name, std::vector<UseDeclaration> uses) {
    return {std::move(name), PassQueue::Compute, std::move(uses), false};
}
UseDeclaration create(std::string name) {
    return {Kind::Create,
            std::move(name),
            {},
            ResourceUse::StorageWrite,
            0,
            TransientImageDesc{ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT}};
}
UseDeclaration read(std::string name) { return {Kind::Read, std::move(name), {}, ResourceUse::StorageRead, 0, {}}; }
UseDeclaration modify(std::string in, std::string out) {
    return {Kind::Modify, std::move(in), std::move(out), ResourceUse::StorageReadWrite, 0, {}};
}

std::string compileError(const GraphDeclaration& declaration) {
    try {
        compileGraph(declaration, fakeDevice());
    } catch (const Error& error) {
        return error.what();
    }
    return "(compiled)";
}

TEST(RenderGraphCompiler, TwoModifiersOfOneResourceAreAnError) {
    GraphDeclaration graph;
    graph.passes = {computePass("make", {create("a")}), computePass("m1", {modify("a", "b")}),
                    computePass("m2", {modify("a", "c")})};
    graph.outputs = {"b", "c"};
    EXPECT_EQ(compileError(graph), "passes 'm1' and 'm2' both modify 'a'");
}

TEST(RenderGraphCompiler, AReaderOrderedOnlyBeforeAModifierIsStillCulled) {
    // "side" reads a before "bump" modifies it, but nothing needs "side": culled.
    GraphDeclaration graph;
    graph.passes = {computePass("make", {create("a")}), computePass("side", {read("a"), create("unused")}),
                    computePass("bump", {modify("a", "b")})};
    graph.outputs = {"b"};
    const CompiledGraph compiled = compileGraph(graph, fakeDevice());
    ASSERT_EQ(compiled.culled, std::vector<uint32_t>{1});
    ASSERT_EQ(compiled.passes.size(), 2u);
    EXPECT_EQ(compiled.passes[1].name, "bump");
}

// A history (keepContent) outlives the frame whether the graph caches or not: persistent, in a
// block of its own though a transient of a disjoint lifetime could share it, brought from
// UNDEFINED once per allocation and ending each frame in the layout its first use expects. The
// same graph without keepContent shares the memory and keeps nothing.
TEST(RenderGraphCompiler, AHistoryIsPersistentAndNeverSharesItsMemory) {
    for (const bool keep : {true, false})
        for (const bool caching : {true, false}) {
            SCOPED_TRACE(std::string(keep ? "history" : "plain") + (caching ? ", caching" : ", not caching"));
            UseDeclaration history = create("h");
            history.use = ResourceUse::StorageReadWrite;
            std::get<TransientImageDesc>(history.created).keepContent = keep;
            GraphDeclaration graph;
            graph.caching = caching;
            graph.passes = {computePass("early", {create("s")}), computePass("copy", {read("s"), create("t")}),
                            computePass("history", {read("t"), history}), computePass("final", {read("h"), create("out")})};
            graph.outputs = {"out"};
            const CompiledGraph plan = compileGraph(graph, fakeDevice());
            const PhysicalResource& h = plan.physicalOf("h");
            const PhysicalResource& s = plan.physicalOf("s");
            EXPECT_EQ(h.history, keep);
            EXPECT_EQ(h.persistent, keep);
            EXPECT_EQ(h.block == s.block, !keep) << "s lives before h: only a history keeps its memory to itself";
            const uint32_t index = uint32_t(&h - plan.physical.data());
            const auto prologue = std::find_if(plan.persistentPrologue.begin(), plan.persistentPrologue.end(),
                                               [&](const PlannedBarrier& b) { return b.physical == index; });
            ASSERT_EQ(prologue != plan.persistentPrologue.end(), keep);
            if (!keep) continue;
            EXPECT_EQ(prologue->oldLayout, VK_IMAGE_LAYOUT_UNDEFINED);
            EXPECT_EQ(prologue->newLayout, VK_IMAGE_LAYOUT_GENERAL);
            EXPECT_EQ(h.layoutAfterFrame, VK_IMAGE_LAYOUT_GENERAL) << "the next frame's first use finds it as it expects";
        }
}

TEST(RenderGraphCompiler, ImagesSizedRelativeToAnotherFollowItWhereverItIsDeclared) {
    auto half = [](std::string name, std::string of) {
        return UseDeclaration{Kind::Create,
                              std::move(name),
                              {},
                              ResourceUse::StorageWrite,
                              0,
                              TransientImageDesc{ImageSize::relativeTo(std::move(of), 0.5f), VK_FORMAT_R32G32B32A32_SFLOAT}};
    };
    GraphDeclaration graph;
    graph.outputExtent = {37, 10};
    // The coarsest level is declared first: sizes do not depend on declaration order.
    graph.passes = {computePass("level2", {read("l1"), half("l2", "l1")}), computePass("level1", {read("l0"), half("l1", "l0")}),
                    computePass("base", {create("l0")})};
    graph.outputs = {"l2"};
    const CompiledGraph compiled = compileGraph(graph, fakeDevice());
    EXPECT_EQ(compiled.physicalOf("l1").image.width, 19u);  // ceil(37 / 2)
    EXPECT_EQ(compiled.physicalOf("l1").image.height, 5u);
    EXPECT_EQ(compiled.physicalOf("l2").image.width, 10u);  // ceil(19 / 2)
    EXPECT_EQ(compiled.physicalOf("l2").image.height, 3u);
    graph.outputExtent = {64, 64};  // a resize: the same declarations, new sizes
    EXPECT_EQ(compileGraph(graph, fakeDevice()).physicalOf("l2").image.width, 16u);

    graph.passes = {computePass("a", {half("x", "y")}), computePass("b", {half("y", "x")})};
    graph.outputs = {"x", "y"};
    EXPECT_NE(compileError(graph).find("a cycle of relative sizes"), std::string::npos) << compileError(graph);
    graph.passes = {computePass("a", {half("x", "nothing")})};
    graph.outputs = {"x"};
    EXPECT_EQ(compileError(graph), "pass 'a' sizes 'x' relative to 'nothing', which is not an image of the graph");
}

// A chain of modify() whose first name nothing creates, closed on itself, has no memory to name.
TEST(RenderGraphCompiler, AModifyChainThatLoopsIsAnError) {
    GraphDeclaration graph;
    graph.passes = {computePass("self", {modify("a", "a")})};
    graph.outputs = {"a"};
    EXPECT_EQ(
        compileError(graph),
        "pass 'self' modifies 'a' in a chain of modify() that loops back to it: nothing creates or imports its first resource");
    graph.passes = {computePass("there", {modify("a", "b")}), computePass("back", {modify("b", "a")})};
    graph.outputs = {"b"};
    EXPECT_NE(compileError(graph).find("in a chain of modify() that loops back to it"), std::string::npos) << compileError(graph);
}

TEST(RenderGraphCompiler, DeclarationErrorsNameThePassAndTheResource) {
    GraphDeclaration graph;
    graph.passes = {computePass("p", {read("nothing")})};
    graph.outputs = {};
    EXPECT_EQ(compileError(graph), "pass 'p' reads 'nothing', which no pass writes and nothing imports");
    graph.passes = {computePass("p", {create("a"), read("a")})};
    EXPECT_EQ(compileError(graph), "pass 'p' declares 'a' twice (storage write, storage read)");
    graph.passes = {computePass("p", {{Kind::Create,
                                       "a",
                                       {},
                                       ResourceUse::StorageWrite,
                                       0,
                                       TransientImageDesc{ImageSize::relative(1.0f), VK_FORMAT_R8G8B8A8_UNORM}}})};
    graph.outputs = {"a"};
    EXPECT_EQ(compileError(graph), "pass 'p' uses 'a' as storage write, but this device has no storage images of format rgba8");
    graph.passes = {
        computePass("p", {{Kind::Create,
                           "a",
                           {},
                           ResourceUse::StorageWrite,
                           0,
                           TransientImageDesc{ImageSize::relative(1.0f), VK_FORMAT_R16G16B16A16_SFLOAT, 1, true, true}}})};
    graph.outputs = {"a"};
    EXPECT_EQ(compileError(graph), "pass 'p' creates 'a' both kept (keepContent) and recomputed");
    graph.passes = {computePass("p", {{Kind::Create, "b", {}, ResourceUse::StorageWrite, 0, TransientBufferDesc{0}}})};
    graph.outputs = {"b"};
    EXPECT_EQ(compileError(graph), "pass 'p' creates buffer 'b' of size 0");
    graph.passes = {computePass("p", {create("a")}), computePass("q", {read("b"), create("b2")}),
                    computePass("r", {read("b2"), create("b")})};
    EXPECT_EQ(compileError(graph), "render graph: cycle between passes: r -> q -> r");
    // What a pass's handle type says the resource is (readBuffer of an image, modifyImage of a buffer).
    UseDeclaration asBuffer = read("a");
    asBuffer.expects = UseDeclaration::Expects::Buffer;
    graph.passes = {computePass("p", {create("a")}), computePass("q", {asBuffer, create("c")})};
    graph.outputs = {"c"};
    EXPECT_EQ(compileError(graph), "pass 'q' declares 'a' as a buffer, but it is an image");
    UseDeclaration asImage = modify("b", "b2");
    asImage.expects = UseDeclaration::Expects::Image;
    graph.passes = {computePass("p", {{Kind::Create, "b", {}, ResourceUse::StorageWrite, 0, TransientBufferDesc{16}}}),
                    computePass("q", {asImage})};
    graph.outputs = {"b2"};
    EXPECT_EQ(compileError(graph), "pass 'q' declares 'b' as an image, but it is a buffer");
}

}  // namespace
}  // namespace lw

// --- caching: which passes a frame records ------------------------------------------------------

namespace lw {
namespace {

// The random graph made to cache, with about 60% of its passes cacheable and about 20% of its
// images recomputed (TransientImageDesc::recomputed).
GraphDeclaration randomCachingGraph(uint32_t seed) {
    GraphDeclaration declaration = RandomGraph(seed).make();
    declaration.caching = true;
    std::mt19937 random(seed ^ 0x5bd1e995u);
    for (PassDeclaration& pass : declaration.passes) {
        pass.cacheable = std::bernoulli_distribution(0.6)(random);
        for (UseDeclaration& use : pass.uses)
            if (auto* image = std::get_if<TransientImageDesc>(&use.created); image && use.kind == Kind::Create)
                image->recomputed = std::bernoulli_distribution(0.2)(random);
    }
    return declaration;
}

// The first names of the memory that is recomputed and not a graph output (whose memory is kept).
std::set<std::string> recomputedRoots(const GraphDeclaration& declaration, const std::map<std::string, std::string>& root) {
    std::set<std::string> recomputed, outputs;
    for (const std::string& output : declaration.outputs) outputs.insert(root.at(output));
    for (const PassDeclaration& pass : declaration.passes)
        for (const UseDeclaration& use : pass.uses)
            if (const auto* image = std::get_if<TransientImageDesc>(&use.created);
                image && use.kind == Kind::Create && image->recomputed && !outputs.contains(use.resource))
                recomputed.insert(use.resource);
    return recomputed;
}

// Written from the declaration alone: the memory a name lives in is the first name of its
// modify() chain; a pass must run when its inputs changed, when it reads an import, and
// then, transitively, whatever reads what a running pass writes, every other writer of
// the same memory, and the writer of a recomputed name a running pass reads (not kept, so
// remade). A closure by breadth-first search from the changed passes.
std::set<uint32_t> expectedRuns(const GraphDeclaration& declaration, const CompiledGraph& plan,
                                const std::vector<bool>& inputsChanged) {
    std::map<std::string, std::string> root;  // name -> first name of its memory
    std::map<std::string, uint32_t> writerOf;
    for (const ImportDeclaration& import : declaration.imports) root[import.name] = import.name;
    // Modify outputs may be declared before their inputs' writers: resolve until stable.
    for (bool grew = true; grew;) {
        grew = false;
        for (uint32_t p = 0; p < declaration.passes.size(); ++p)
            for (const UseDeclaration& use : declaration.passes[p].uses) {
                if (use.kind == Kind::Create && !root.contains(use.resource)) root[use.resource] = use.resource, grew = true;
                if (use.kind == Kind::Modify && root.contains(use.resource) && !root.contains(use.modifyOutput))
                    root[use.modifyOutput] = root[use.resource], grew = true;
            }
    }
    std::set<std::string> imported;
    for (const ImportDeclaration& import : declaration.imports) imported.insert(import.name);
    std::vector<bool> live(declaration.passes.size(), false);
    for (const CompiledPass& pass : plan.passes) live[pass.declared] = true;
    std::map<std::string, std::set<uint32_t>> memoryWriters;  // root -> passes
    std::vector<std::set<std::string>> readsOf(declaration.passes.size()), writesOf(declaration.passes.size());
    for (uint32_t p = 0; p < declaration.passes.size(); ++p) {
        if (!live[p]) continue;
        for (const UseDeclaration& use : declaration.passes[p].uses) {
            const std::string written = use.kind == Kind::Modify ? use.modifyOutput : use.resource;
            if (use.kind != Kind::Read) {
                writerOf[written] = p;
                writesOf[p].insert(written);
                memoryWriters[root.at(use.resource)].insert(p);
            }
            if (use.kind == Kind::Read || use.kind == Kind::Modify) readsOf[p].insert(use.resource);
        }
    }
    std::set<uint32_t> runs;
    std::vector<uint32_t> queue;
    const auto mark = [&](uint32_t p) {
        if (live[p] && runs.insert(p).second) queue.push_back(p);
    };
    for (uint32_t p = 0; p < declaration.passes.size(); ++p) {
        if (!live[p]) continue;
        const bool readsImport = std::any_of(readsOf[p].begin(), readsOf[p].end(),
                                             [&](const std::string& name) { return imported.contains(root.at(name)); });
        if (inputsChanged[p] || readsImport) mark(p);
    }
    const std::set<std::string> recomputed = recomputedRoots(declaration, root);
    while (!queue.empty()) {
        const uint32_t q = queue.back();
        queue.pop_back();
        for (uint32_t p = 0; p < declaration.passes.size(); ++p)
            for (const std::string& name : readsOf[p])
                if (writerOf.contains(name) && writerOf[name] == q) mark(p);
        for (const std::string& name : writesOf[q])
            for (uint32_t p : memoryWriters[root.at(name)]) mark(p);
        for (const std::string& name : readsOf[q])
            if (recomputed.contains(root.at(name)) && writerOf.contains(name) && !writesOf[q].contains(name))
                mark(writerOf[name]);
    }
    return runs;
}

TEST(RenderGraphCaching, RandomGraphsAndChangesRunWhatTheClosureSays) {
    const uint32_t first = test::testSeed();
    std::mt19937 random(first);
    size_t skipped = 0, live = 0;
    for (uint32_t seed = first; seed < first + 2000 && !HasFailure(); ++seed) {
        SCOPED_TRACE("caching graph seed " + std::to_string(seed));
        const GraphDeclaration declaration = randomCachingGraph(seed);
        const CompiledGraph plan = compileGraph(declaration, fakeDevice());
        for (int change = 0; change < 4; ++change) {
            // From nothing changed to everything changed; non-cacheable passes always change.
            const double share = change / 3.0;
            std::vector<bool> inputsChanged(declaration.passes.size());
            for (uint32_t p = 0; p < declaration.passes.size(); ++p)
                inputsChanged[p] = !declaration.passes[p].cacheable || std::bernoulli_distribution(share)(random);
            const std::vector<bool> runs = passesToRun(declaration, plan, inputsChanged);
            const std::set<uint32_t> expected = expectedRuns(declaration, plan, inputsChanged);
            for (const CompiledPass& pass : plan.passes) {
                EXPECT_EQ(runs[pass.declared], expected.contains(pass.declared)) << pass.name << ", change " << change;
                skipped += !runs[pass.declared];
                ++live;
            }
            for (uint32_t p : plan.culled) EXPECT_FALSE(runs[p]);
        }
    }
    // The closure above must be able to tell: a good share of the passes is skipped.
    EXPECT_GT(skipped, live / 20);
    std::printf("%zu of %zu live passes skipped\n", skipped, live);
}

// Without caching every live pass runs, whatever changed, and nothing is persistent.
TEST(RenderGraphCaching, AGraphThatDoesNotCacheRunsEveryPass) {
    const uint32_t first = test::testSeed();
    for (uint32_t seed = first; seed < first + 300; ++seed) {
        GraphDeclaration declaration = randomCachingGraph(seed);
        declaration.caching = false;
        const CompiledGraph plan = compileGraph(declaration, fakeDevice());
        const std::vector<bool> runs = passesToRun(declaration, plan, std::vector<bool>(declaration.passes.size(), false));
        for (const CompiledPass& pass : plan.passes) EXPECT_TRUE(runs[pass.declared]) << pass.name << ", seed " << seed;
        for (const PhysicalResource& physical : plan.physical) EXPECT_FALSE(physical.persistent) << physical.name;
    }
}

// What a cacheable pass writes for another pass or for the application keeps its content:
// persistent exactly then, never in a block with anything else, and every frame ends in the
// layout the next one starts in (the prologue's, which the first barrier of the frame
// expects).
TEST(RenderGraphCaching, PersistentResourcesAreWhatCachedPassesLeaveAndKeepTheirState) {
    const uint32_t first = test::testSeed();
    size_t persistent = 0;
    for (uint32_t seed = first; seed < first + 2000 && !HasFailure(); ++seed) {
        SCOPED_TRACE("caching graph seed " + std::to_string(seed));
        const GraphDeclaration declaration = randomCachingGraph(seed);
        const CompiledGraph plan = compileGraph(declaration, fakeDevice());
        for (uint32_t i = 0; i < plan.physical.size(); ++i) {
            const PhysicalResource& physical = plan.physical[i];
            if (!physical.transient() || physical.first < 0) continue;
            bool cacheableWriter = false, otherReader = false;
            std::set<uint32_t> writers;
            for (const CompiledPass& pass : plan.passes)
                for (size_t u = 0; u < plan.uses[pass.declared].size(); ++u)
                    if (plan.resources[plan.uses[pass.declared][u].resource].physical == i &&
                        declaration.passes[pass.declared].uses[u].kind != Kind::Read) {
                        writers.insert(pass.declared);
                        cacheableWriter = cacheableWriter || declaration.passes[pass.declared].cacheable;
                    }
            for (const CompiledPass& pass : plan.passes)
                for (size_t u = 0; u < plan.uses[pass.declared].size(); ++u)
                    if (plan.resources[plan.uses[pass.declared][u].resource].physical == i &&
                        declaration.passes[pass.declared].uses[u].kind == Kind::Read && !writers.contains(pass.declared))
                        otherReader = true;
            bool recomputed = false;  // as declared by the use that creates it
            for (const PassDeclaration& pass : declaration.passes)
                for (const UseDeclaration& use : pass.uses)
                    if (const auto* image = std::get_if<TransientImageDesc>(&use.created);
                        image && use.kind == Kind::Create && use.resource == physical.name)
                        recomputed = image->recomputed;
            EXPECT_EQ(physical.persistent, cacheableWriter && ((otherReader && !recomputed) || physical.output)) << physical.name;
            if (!physical.persistent) continue;
            ++persistent;
            EXPECT_EQ(plan.blocks[physical.block].occupants.size(), 1u) << physical.name << " shares its memory";
            if (!physical.isImage) continue;
            const auto prologue = std::find_if(plan.persistentPrologue.begin(), plan.persistentPrologue.end(),
                                               [&](const PlannedBarrier& b) { return b.physical == i; });
            ASSERT_NE(prologue, plan.persistentPrologue.end()) << physical.name;
            EXPECT_EQ(prologue->oldLayout, VK_IMAGE_LAYOUT_UNDEFINED);
            EXPECT_EQ(physical.layoutAfterFrame, prologue->newLayout) << physical.name;
            for (const CompiledPass& pass : plan.passes) {
                const auto barrier = std::find_if(pass.barriersBefore.begin(), pass.barriersBefore.end(),
                                                  [&](const PlannedBarrier& b) { return b.physical == i; });
                if (barrier == pass.barriersBefore.end()) continue;
                EXPECT_EQ(barrier->oldLayout, prologue->newLayout) << physical.name << " before " << pass.name;
                break;
            }
        }
    }
    EXPECT_GT(persistent, 100u);
}

}  // namespace
}  // namespace lw
