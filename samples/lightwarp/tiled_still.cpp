#include "tiled_still.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <span>

#include "interrupt.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/tone_map_math.hpp"
#include "render_run.hpp"

namespace lw::cli {
namespace {

// The graph's device memory per pixel is measured at this side, where its fixed part (buffers,
// the meter's partials) is already small against the images.
constexpr uint32_t kProbeSide = 256;
// Room left for what the estimate misses (the readback's staging buffer, block rounding).
constexpr double kMemoryMargin = 1.5;
// More than any graph of the built-in nodes allocates per pixel (the default: under 80 bytes;
// docs/tiling.md); a custom graph above it at a size this small is left to the untiled render.
constexpr double kSurelyEnoughBytesPerPixel = 1024;
// Tile cores tried from the largest down: fewer tiles repeat fewer aprons.
constexpr uint32_t kLargestCore = 4096, kSmallestCore = 256;
constexpr uint32_t kBandRows = 64;

uint32_t alignDown(uint32_t value, uint32_t alignment) { return value / alignment * alignment; }

// What `node`'s input `slot` is connected to ("node.slot"), or empty.
std::string inputOf(const NodeGraph& nodes, const std::string& node, const std::string& slot) {
    for (const Connection& connection : nodes.connections())
        if (connection.to.node == node && connection.to.slot == slot) return connection.from.text();
    return {};
}

// The rendered range of one axis for a core [coreStart, coreStart + coreSize) of an image side `size`.
std::pair<uint32_t, uint32_t> regionOf(uint32_t coreStart, uint32_t coreSize, uint32_t size, uint32_t apron,
                                       const TileFootprint& footprint) {
    uint32_t start = alignDown(coreStart > apron ? coreStart - apron : 0, footprint.alignment);
    uint32_t end = std::min<uint64_t>(size, uint64_t{coreStart} + coreSize + apron);
    if (end - start < footprint.minimumSide) {
        end = std::min(size, start + footprint.minimumSide);
        if (end - start < footprint.minimumSide)
            start = alignDown(end > footprint.minimumSide ? end - footprint.minimumSide : 0, footprint.alignment);
    }
    return {start, end - start};
}

// Device memory the graph takes per pixel: compiled at kProbeSide, where it allocates its images.
double graphBytesPerPixel(RenderSetup& setup) {
    const uint32_t width = setup.width, height = setup.height;
    setup.width = setup.height = kProbeSide;
    RenderGraph graph(*setup.context);
    try {
        setup.build(graph);
        graph.compile();
    } catch (...) {
        setup.width = width, setup.height = height;
        throw;
    }
    setup.width = width, setup.height = height;
    return double(graph.statistics().allocatedBytes) / (double(kProbeSide) * kProbeSide);
}

// What the device-local heaps have left, the most of any.
double deviceMemoryLeft(const Context& context) {
    double left = 0;
    for (const HeapUsage& heap : context.memoryHeaps()) {
        if (!heap.deviceLocal) continue;
        const VkDeviceSize used = context.memoryBudgetSupported() ? heap.usage : heap.engineBytes;
        const VkDeviceSize size = context.memoryBudgetSupported() ? heap.budget : heap.size;
        left = std::max(left, size > used ? double(size - used) : 0.0);
    }
    return left;
}

bool fitsDevice(double bytesPerPixel, double pixels, double left) { return bytesPerPixel * pixels * kMemoryMargin <= left; }

// The largest core whose region fits the device (kSmallestCore when none does).
uint32_t chooseCore(RenderSetup& setup, uint32_t apron, const TileFootprint& footprint) {
    // The readback of a region is its RGBA32F copy, in host-visible memory of the same heap on
    // lavapipe.
    const double bytesPerPixel = graphBytesPerPixel(setup) + 16.0;
    const double left = deviceMemoryLeft(*setup.context);
    uint32_t core = kLargestCore;
    while (core > kSmallestCore) {
        const double side = double(core) + 2.0 * apron + footprint.alignment;
        if (fitsDevice(bytesPerPixel, side * side, left)) break;
        core /= 2;
    }
    return core;
}

// The cores' linear colour as the image's RGBA32F rows, in a temporary file removed when closed:
// the image's float copy never lies in memory.
class SpillFile {
public:
    SpillFile(uint32_t width, uint32_t height) : width_(width), file_(std::tmpfile()) {
        if (!file_)
            throw Error("the tiled still's temporary file (" + std::to_string(bytes(width, height) >> 20) +
                        " MiB of linear colour): cannot create it");
    }
    ~SpillFile() { std::fclose(file_); }
    SpillFile(const SpillFile&) = delete;
    SpillFile& operator=(const SpillFile&) = delete;

    void write(uint32_t row, uint32_t column, std::span<const float> texels) {
        seek(row, column);
        if (std::fwrite(texels.data(), sizeof(float), texels.size(), file_) != texels.size()) fail("write");
    }
    void read(uint32_t firstRow, std::span<float> texels) {
        seek(firstRow, 0);
        if (std::fread(texels.data(), sizeof(float), texels.size(), file_) != texels.size()) fail("read");
    }

private:
    static uint64_t bytes(uint64_t width, uint64_t rows) { return width * rows * 4 * sizeof(float); }
    void seek(uint32_t row, uint32_t column) {
        if (fseeko(file_, off_t(bytes(width_, row) + bytes(column, 1)), SEEK_SET) != 0) fail("seek in");
    }
    [[noreturn]] void fail(const char* what) const {
        throw Error(std::string("the tiled still's temporary file: cannot ") + what + " it (is the disk of the " +
                    "temporary directory full?)");
    }
    uint32_t width_;
    std::FILE* file_;
};

// The ToneMap meter's rule (docs/tone_map.md) over the cores, in double precision: ln L of the
// metered pixels, for the covered ones and for all.
struct ExposureMeter {
    double coveredLogSum = 0, allLogSum = 0;
    uint64_t coveredCount = 0, allCount = 0;

    void add(std::span<const float> texels) {
        for (size_t i = 0; i < texels.size(); i += 4) {
            const glm::vec3 radiance(texels[i], texels[i + 1], texels[i + 2]);
            if (!isMetered(radiance)) continue;
            const double logLuminance = meteredLogLuminance(glm::dvec3(radiance));
            allLogSum += logLuminance;
            ++allCount;
            if (texels[i + 3] > 0.5f) {
                coveredLogSum += logLuminance;
                ++coveredCount;
            }
        }
    }
    float ev(const Node& toneMap) const {
        const double compensation = toneMap.param<double>("exposure");
        if (toneMap.param<std::string>("exposure_mode") == "manual") return float(compensation);
        const bool anyCovered = coveredCount > 0;
        const uint64_t count = anyCovered ? coveredCount : allCount;
        const double meanLog =
            count > 0 ? (anyCovered ? coveredLogSum : allLogSum) / double(count) : std::log(kMeteredLuminanceFloor);
        return float(autoExposureEv(meanLog, toneMap.param<double>("key"), compensation));
    }
};

// setup's extent and window for one tile, and the slots read back as the graph's only outputs
// (the GPU's tone map of a tile is not needed); the whole image's and the outputs again afterwards.
class TileScope {
public:
    TileScope(RenderSetup& setup, const std::vector<std::string>& slots)
        : setup_(setup), width_(setup.width), height_(setup.height), outputs_(setup.nodes.outputs()) {
        setup.nodes.clearOutputs();
        for (const std::string& slot : slots) setup.nodes.addOutput(slot);
    }
    ~TileScope() {
        setup_.width = width_, setup_.height = height_;
        setup_.inputs.window = {};
        setup_.nodes.clearOutputs();
        for (const SlotRef& output : outputs_) setup_.nodes.addOutput(output.text());
    }
    TileScope(const TileScope&) = delete;
    TileScope& operator=(const TileScope&) = delete;
    void select(const Tile& tile) {
        setup_.width = tile.extent.x, setup_.height = tile.extent.y;
        setup_.inputs.window = {tile.origin, {width_, height_}};
    }

private:
    RenderSetup& setup_;
    uint32_t width_, height_;
    std::vector<SlotRef> outputs_;
};

}  // namespace

TileFootprint graphFootprint(const NodeGraph& nodes, const std::vector<std::string>& slots, uint32_t width, uint32_t height) {
    TileFootprint total;
    std::set<std::string> seen;
    std::vector<std::string> pending;
    for (const std::string& slot : slots) pending.push_back(SlotRef::parse(slot, "tiling").node);
    while (!pending.empty()) {
        const std::string name = pending.back();
        pending.pop_back();
        if (!seen.insert(name).second) continue;
        const Node& node = nodes.node(name);
        const std::optional<TileFootprint> footprint = node.tileFootprint(width, height);
        if (!footprint)
            throw Error("a still in tiles: " + node.label() + " does not say how far its pixels reach (its tile footprint)");
        total.radius += footprint->radius;
        total.alignment = std::max(total.alignment, footprint->alignment);
        total.minimumSide = std::max(total.minimumSide, footprint->minimumSide);
        for (const Connection& connection : nodes.connections())
            if (connection.to.node == name) pending.push_back(connection.from.node);
    }
    return total;
}

std::vector<Tile> cutIntoTiles(uint32_t width, uint32_t height, uint32_t core, uint32_t apron, const TileFootprint& footprint) {
    std::vector<Tile> tiles;
    for (uint32_t y = 0; y < height; y += core) {
        for (uint32_t x = 0; x < width; x += core) {
            Tile tile;
            tile.coreOrigin = {x, y};
            tile.coreExtent = {std::min(core, width - x), std::min(core, height - y)};
            const auto [left, columns] = regionOf(x, tile.coreExtent.x, width, apron, footprint);
            const auto [top, rows] = regionOf(y, tile.coreExtent.y, height, apron, footprint);
            tile.origin = {left, top};
            tile.extent = {columns, rows};
            tiles.push_back(tile);
        }
    }
    return tiles;
}

bool needsTiles(RenderSetup& setup) {
    // Far below the device's memory no graph needs tiles: no probe for the everyday render.
    const double pixels = double(setup.width) * setup.height, left = deviceMemoryLeft(*setup.context);
    if (fitsDevice(kSurelyEnoughBytesPerPixel, pixels, left)) return false;
    double bytesPerPixel;
    try {
        bytesPerPixel = graphBytesPerPixel(setup);
    } catch (const Error&) {
        return false;  // the untiled render names what is wrong with the graph, at its own size
    }
    return !fitsDevice(bytesPerPixel, pixels, left);
}

bool renderStill(RenderSetup& setup, const StillRequest& request) {
    const uint32_t width = setup.width, height = setup.height;
    const SlotRef output = setup.nodes.outputs().front();  // a copy: TileScope replaces the outputs
    const Node& toneMapNode = setup.nodes.node(output.node);
    if (toneMapNode.typeInfo().type != "ToneMap" || output.slot != "color")
        throw Error("a still in tiles needs the graph's output to be a ToneMap's color, not " + output.text());
    if (!inputOf(setup.nodes, output.node, "exposure").empty())
        throw Error("a still in tiles meters its own exposure: " + toneMapNode.label() + " may not take another's");
    const std::string linear = inputOf(setup.nodes, output.node, "color");
    const VkExtent2D viewport{setup.context->properties().limits.maxViewportDimensions[0],
                              setup.context->properties().limits.maxViewportDimensions[1]};
    if (width > viewport.width || height > viewport.height)
        throw Error("a still in tiles of " + std::to_string(width) + "x" + std::to_string(height) +
                    ": over the device's largest viewport, " + std::to_string(viewport.width) + "x" +
                    std::to_string(viewport.height) + " (every tile sees the whole image's)");

    // The linear colour first, then the AOVs, each spilled to its own file.
    std::vector<std::string> slots{linear};
    for (const auto& [slot, file] : request.aovs) slots.push_back(slot);
    const TileFootprint footprint = graphFootprint(setup.nodes, slots, width, height);
    const uint32_t apron = request.apron.value_or(footprint.radius);
    const uint32_t core = request.tileCore ? *request.tileCore : chooseCore(setup, apron, footprint);
    const std::vector<Tile> tiles = cutIntoTiles(width, height, core, apron, footprint);
    std::vector<std::unique_ptr<SpillFile>> spills;
    for (size_t i = 0; i < slots.size(); ++i) spills.push_back(std::make_unique<SpillFile>(width, height));
    ExposureMeter meter;
    {
        TileScope scope(setup, slots);
        auto nextProgress = std::chrono::steady_clock::now() + std::chrono::seconds(1);
        for (size_t t = 0; t < tiles.size(); ++t) {
            const Tile& tile = tiles[t];
            scope.select(tile);
            const RenderResult result = renderAndRead(setup, request.frames, slots);
            if (result.interrupted || interruptRequested()) return false;
            const glm::uvec2 inRegion = glm::uvec2(tile.coreOrigin - tile.origin);
            for (size_t i = 0; i < slots.size(); ++i) {
                const ImageRGBA32F& image = result.images.at(slots[i]);
                for (uint32_t row = 0; row < tile.coreExtent.y; ++row) {
                    const size_t first = (size_t{inRegion.y + row} * image.width + inRegion.x) * 4;
                    const std::span<const float> texels(image.texels.data() + first, size_t{tile.coreExtent.x} * 4);
                    if (i == 0) meter.add(texels);
                    spills[i]->write(uint32_t(tile.coreOrigin.y) + row, uint32_t(tile.coreOrigin.x), texels);
                }
            }
            if (std::chrono::steady_clock::now() >= nextProgress) {
                std::fprintf(stderr, "lightwarp: rendered %zu of %zu tiles\n", t + 1, tiles.size());
                nextProgress = std::chrono::steady_clock::now() + std::chrono::seconds(1);
            }
        }
    }

    const float ev = meter.ev(toneMapNode);
    const float exposureScale = std::exp2(ev);
    const ToneOperator op = static_cast<ToneOperator>(toneMapNode.enumIndex("operator"));
    const bool opaque = toneMapNode.param<std::string>("background") == "opaque";
    writeImageInBands(
        request.out, width, height, request.pngBits, kBandRows, [&](uint32_t firstRow, uint32_t, std::span<float> values) {
            spills[0]->read(firstRow, values);
            if (request.linear) return;
            // shaders/tone_map.comp on the CPU, in float as there.
            for (size_t i = 0; i < values.size(); i += 4) {
                const glm::vec3 display = toneMap(glm::vec3(values[i], values[i + 1], values[i + 2]), exposureScale, op);
                values[i] = display.r, values[i + 1] = display.g, values[i + 2] = display.b;
                values[i + 3] = opaque ? 1.0f : std::clamp(values[i + 3], 0.0f, 1.0f);
            }
        });
    for (size_t i = 1; i < slots.size(); ++i)
        writeImageInBands(request.aovs[i - 1].second, width, height, 8, kBandRows,
                          [&](uint32_t firstRow, uint32_t, std::span<float> values) { spills[i]->read(firstRow, values); });
    std::printf("%ux%u in %zu tiles (core %u px, apron %u px), %u frames each, EV %.3f\n", width, height, tiles.size(), core,
                apron, request.frames, double(ev));
    return true;
}

}  // namespace lw::cli
