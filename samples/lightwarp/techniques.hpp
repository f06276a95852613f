#pragma once
// The depiction techniques that `--techniques` names (docs/techniques.md): pictures of the
// built-in graph side by side, on one G-buffer, one shape analysis and one light. Every panel
// but the false-colour `curvature` and the `lit_sphere` pictures is tone mapped at the unwarped
// image's exposure, and every shaded technique's linear image is measured against the unwarped
// one.
#include <array>
#include <span>
#include <string>
#include <vector>

#include "lightwarp/enhancement_target.hpp"
#include "lightwarp/node_graph.hpp"

namespace lw::cli {

struct Technique {
    const char* name;
    const char* summary;  // one line for --help
    const char* display;  // the tone-mapped slot: the panel
    const char* linear;   // the linear radiance measured against `unwarped`; nullptr: not measured
    // Its strength: parameters of one node, set together to one value (0: no enhancement),
    // which `auto` chooses (matched_strength.hpp); no node for a technique without one.
    const char* strengthNode = nullptr;
    std::array<const char*, 2> strengthParams{};
    // The `auto` search's first strength: the parameter's default, or this where that default
    // is 0, "off" (Shade's `scaling`).
    double firstStrength = 0.0;
};

// Every technique, in the order --help lists them.
std::span<const Technique> techniques();
// "unwarped,warped,curvature": today's three panels.
inline constexpr const char* kDefaultTechniques = "unwarped,warped,curvature";
// --help's lines, one per technique, indented by `indent` spaces.
std::string techniquesHelp(size_t indent);

// A comma-separated list of names, in the order given; throws lw::Error naming `option` for an
// unknown, repeated or empty name.
std::vector<const Technique*> parseTechniques(const std::string& list, const std::string& option);

// Adds to the built-in graph, once, what `chosen` needs beyond its own nodes, and connects every
// panel's ToneMap but the curvature legend's and the lit spheres' to the unwarped image's
// exposure. Nodes added: `radiance_scaling` (RadianceScaling on the analysis, `shape.curvature`,
// at its scale), `radiance_scaling_per_light` (a Shade scaling each light by the same analysis,
// following `lighting` as `unwarped` does), `lit_sphere` (RadianceScaling's lit_sphere display on
// the same analysis) and `cavity` (ScreenCavity on `unwarped.color`), each with a `<name>_tonemap`.
void addTechniques(NodeGraph& graph, std::span<const Technique* const> chosen);

}  // namespace lw::cli
