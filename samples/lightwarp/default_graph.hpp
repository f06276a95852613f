#pragma once
#include "lightwarp/node_graph.hpp"

namespace lw::cli {

// The lightwarp pipeline: G-buffer -> shape analysis -> warped lighting ->
// tone map, plus the unwarped baseline and a curvature picture (culled unless asked for).
// `lightwarp graph --save FILE` writes it out as a starting point for custom graphs.
NodeGraph defaultGraph();

// Names of the default graph's slots that `--aov NAME=FILE` and `--compare` refer to.
struct DefaultSlots {
    static constexpr const char* finalColor = "tonemap.color";
    static constexpr const char* normal = "gbuffer.normal";
    static constexpr const char* depth = "gbuffer.depth";
    static constexpr const char* albedo = "gbuffer.albedo";
    static constexpr const char* color = "lighting.color";
    static constexpr const char* curvature = "shape.curvature";
    static constexpr const char* unwarpedColor = "unwarped_tonemap.color";
    static constexpr const char* curvaturePicture = "curvature_tonemap.color";
    // Every technique's panel takes the unwarped ToneMap's exposure (techniques.hpp): one
    // exposure for all panels (docs/tone_map.md).
    static constexpr const char* unwarpedExposure = "unwarped_tonemap.exposure";
};

// The slot an `--aov` name reads: normal, depth, albedo, color (linear HDR before tone
// mapping) and curvature name the slots above; anything else is a node.slot of the graph.
std::string aovSlot(const std::string& name);

}  // namespace lw::cli
