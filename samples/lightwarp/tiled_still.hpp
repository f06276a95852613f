#pragma once
// Stills larger than the device (docs/tiling.md): the image cut into tiles, each rendered with
// an apron as wide as the footprint of the graph's passes through the whole image's camera
// (ImageWindow), the cores' linear colour spilled to a temporary file, the exposure metered over
// the whole image, and the file written a band of rows at a time. Also the path of 16-bit PNGs,
// tiled or not: the GPU tone map stores 8 bits.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "lightwarp/node.hpp"
#include "lightwarp/node_graph.hpp"
#include "render_setup.hpp"

namespace lw::cli {

// The footprint of everything `slots` depend on in `nodes`, for an image of width x height:
// the radii add up along the graph (a sum over the nodes upstream, an upper bound), the
// alignment and smallest side are the largest. Throws lw::Error naming a node upstream whose
// footprint is not known.
TileFootprint graphFootprint(const NodeGraph& nodes, const std::vector<std::string>& slots, uint32_t width, uint32_t height);

struct Tile {
    glm::ivec2 origin{0};  // rendered region, in image pixels: the core and its apron, inside the image
    glm::uvec2 extent{0};
    glm::ivec2 coreOrigin{0};  // the pixels this tile contributes
    glm::uvec2 coreExtent{0};
};

// Cores of side `core` (smaller at the right and bottom edges) in rows from the top; each
// region is its core grown by `apron`, its origin rounded down to a multiple of
// footprint.alignment, clipped to the image, and grown to footprint.minimumSide (within the
// image) where it is smaller.
std::vector<Tile> cutIntoTiles(uint32_t width, uint32_t height, uint32_t core, uint32_t apron, const TileFootprint& footprint);

struct StillRequest {
    std::filesystem::path out;  // .png, .jpg or .exr
    bool linear = false;        // the ToneMap's linear input rather than its display values (.exr)
    uint32_t pngBits = 8;
    uint32_t frames = 1;
    std::optional<uint32_t> tileCore;                                 // none: chosen from the device's memory
    std::optional<uint32_t> apron;                                    // none: the graph's footprint radius (smaller: for tests)
    std::vector<std::pair<std::string, std::filesystem::path>> aovs;  // graph slot, float .exr
};

// Whether setup's graph at its full extent needs more device memory than the device has left,
// judged from the graph compiled at a small extent (its bytes per pixel). False when it does
// not compile there: the untiled render reports why.
bool needsTiles(RenderSetup& setup);

// Renders setup.nodes' first output (a ToneMap's color, or request.linear its linear input) in
// tiles and writes request.out, and the AOVs assembled from the same tiles. False when SIGINT/SIGTERM stopped it (nothing written).
// Throws lw::Error for a graph that cannot be tiled, naming why.
bool renderStill(RenderSetup& setup, const StillRequest& request);

}  // namespace lw::cli
