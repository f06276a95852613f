#include "default_graph.hpp"

#include <map>

namespace lw::cli {

NodeGraph defaultGraph() {
    NodeGraph graph;
    graph.addNode("GBuffer", "gbuffer");
    graph.addNode("ShapeAnalysis", "shape");
    graph.addNode("WarpedLighting", "lighting");
    graph.addNode("ToneMap", "tonemap");
    graph.addNode("Shade", "unwarped");
    graph.addNode("ToneMap", "unwarped_tonemap");
    graph.addNode("CurvatureView", "curvature_view");
    // A false-colour picture: its colours are the legend, so no metering.
    graph.addNode("ToneMap", "curvature_tonemap").setParam("exposure_mode", "manual");
    for (const char* slot : {"normal", "depth"}) {
        graph.connect(std::string("gbuffer.") + slot, std::string("shape.") + slot);
    }
    for (const char* slot : {"normal", "depth", "albedo"}) {
        graph.connect(std::string("gbuffer.") + slot, std::string("lighting.") + slot);
        graph.connect(std::string("gbuffer.") + slot, std::string("unwarped.") + slot);
    }
    graph.connect("shape.curvature", "lighting.curvature");
    // Read only by what the unwarped image shares with the warped one's material (the lit-sphere
    // pair) or by a radiance scaling set on it: otherwise the analysis is not run for it.
    graph.connect("shape.curvature", "unwarped.curvature");
    graph.connect("lighting.color", "tonemap.color");
    graph.connect("unwarped.color", "unwarped_tonemap.color");
    graph.connect("shape.curvature", "curvature_view.curvature");
    graph.connect("curvature_view.color", "curvature_tonemap.color");
    graph.addOutput(DefaultSlots::finalColor);
    return graph;
}

std::string aovSlot(const std::string& name) {
    static const std::map<std::string, std::string> named = {
        {"normal", DefaultSlots::normal}, {"depth", DefaultSlots::depth},         {"albedo", DefaultSlots::albedo},
        {"color", DefaultSlots::color},   {"curvature", DefaultSlots::curvature},
    };
    auto it = named.find(name);
    return it != named.end() ? it->second : name;
}

}  // namespace lw::cli
