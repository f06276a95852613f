#include "techniques.hpp"

#include <algorithm>
#include <set>

#include "default_graph.hpp"
#include "lightwarp/error.hpp"
#include "options.hpp"

namespace lw::cli {
namespace {

// The per-light radiance scaling's enhancement: the RadianceScaling node's default, MeshLab's.
constexpr double kDefaultScaling = 0.5;

constexpr Technique kTechniques[] = {
    {"unwarped", "the same lights without the warp (Shade)", DefaultSlots::unwarpedColor, "unwarped.color"},
    {"warped", "light warping (WarpedLighting)", "warped_tonemap.color", DefaultSlots::color, "lighting", {"strength"}},
    {"radiance_scaling",
     "radiance scaling, I3D 2010, of the unwarped image by the analysis' curvature (RadianceScaling)",
     "radiance_scaling_tonemap.color",
     "radiance_scaling.color",
     "radiance_scaling",
     {"enhancement"}},
    {"radiance_scaling_per_light",
     "radiance scaling, I3D 2010's versatile form: every light and environment direction of the unwarped shading "
     "scaled by the analysis' curvature (Shade, `scaling`)",
     "radiance_scaling_per_light_tonemap.color",
     "radiance_scaling_per_light.color",
     "radiance_scaling_per_light",
     {"scaling"},
     kDefaultScaling},
    {"cavity",
     "Blender Workbench's screen-space cavity on the unwarped image (ScreenCavity)",
     "cavity_tonemap.color",
     "cavity.color",
     "cavity",
     {"ridge", "valley"}},
    {"lit_sphere",
     "MeshLab's lit spheres: a convex/concave pair (procedural, or images from files) mixed and scaled by the analysis' "
     "curvature (RadianceScaling), not measured",
     "lit_sphere_tonemap.color", nullptr},
    {"curvature", "the analysis' curvature in false colour (CurvatureView), not measured", DefaultSlots::curvaturePicture,
     nullptr},
};

// The ToneMap that makes a technique's panel from its linear `color`, and the unwarped image's
// exposure it takes.
void addPanelToneMap(NodeGraph& graph, const std::string& technique, const std::string& color) {
    graph.addNode("ToneMap", technique + "_tonemap");
    graph.connect(color, technique + "_tonemap.color");
    graph.connect(DefaultSlots::unwarpedExposure, technique + "_tonemap.exposure");
}

// A RadianceScaling node `name` on the G-buffer and the analysis' curvature, at its scale
// (followAnalysisScale keeps it so), showing `display`.
Node& addAnalysisScaling(NodeGraph& graph, const std::string& name, const char* display) {
    Node& scaling = graph.addNode("RadianceScaling", name);
    scaling.setParam("curvature_source", "analysis");
    scaling.setParam("analysis_scale", graph.node("shape").params().at("scale"));
    scaling.setParam("display", display);
    for (const char* slot : {"normal", "depth", "albedo"}) graph.connect(std::string("gbuffer.") + slot, name + "." + slot);
    graph.connect(DefaultSlots::curvature, name + ".curvature");
    return scaling;
}

}  // namespace

std::span<const Technique> techniques() { return kTechniques; }

std::string techniquesHelp(size_t indent) {
    std::string text;
    for (const Technique& technique : kTechniques) {
        std::string name = technique.name;
        name.resize(std::max<size_t>(name.size() + 2, 18), ' ');
        text += std::string(indent, ' ') + name + technique.summary + "\n";
    }
    return text;
}

std::vector<const Technique*> parseTechniques(const std::string& list, const std::string& option) {
    return parseNameList(list, option, std::span<const Technique>(kTechniques), "technique");
}

void addTechniques(NodeGraph& graph, std::span<const Technique* const> chosen) {
    const auto wanted = [&](const char* name) {
        return std::any_of(chosen.begin(), chosen.end(), [&](const Technique* t) { return std::string(t->name) == name; });
    };
    // The warped panel: the final image's linear input at the unwarped exposure, beside the
    // final `tonemap`, which keeps its own metering.
    if (wanted("warped")) addPanelToneMap(graph, "warped", DefaultSlots::color);
    if (wanted("radiance_scaling")) {
        // Lightwarp's form of radiance scaling: the curvature of the same analysis as the warp
        // scaling the unwarped image's radiance (its lights and environment, sky included) at
        // that image's exposure, so that the panel and its measures differ from the unwarped one
        // by the scaling alone.
        addAnalysisScaling(graph, "radiance_scaling", "radiance");
        graph.connect("unwarped.color", "radiance_scaling.color");
        graph.connect(DefaultSlots::unwarpedExposure, "radiance_scaling.exposure");
        addPanelToneMap(graph, "radiance_scaling", "radiance_scaling.color");
    }
    if (wanted("radiance_scaling_per_light")) {
        // The paper's "versatile" form: the scaling inside the lighting, per light and per
        // environment direction, on the unwarped shading of the same lights (the node follows
        // `lighting`'s parameters as `unwarped` does, render_setup.hpp) and the same analysis.
        Node& shade = graph.addNode("Shade", "radiance_scaling_per_light");
        shade.setParam("scaling", kDefaultScaling);
        shade.setParam("scale", graph.node("shape").params().at("scale"));
        for (const char* slot : {"normal", "depth", "albedo"})
            graph.connect(std::string("gbuffer.") + slot, std::string("radiance_scaling_per_light.") + slot);
        graph.connect(DefaultSlots::curvature, "radiance_scaling_per_light.curvature");
        addPanelToneMap(graph, "radiance_scaling_per_light", "radiance_scaling_per_light.color");
    }
    if (wanted("lit_sphere")) {
        // The spheres are pictures, shown as they are (EV 0, clamped) rather than at the unwarped
        // exposure; not measured, as they replace the lighting rather than enhance it.
        addAnalysisScaling(graph, "lit_sphere", "lit_sphere");
        Node& toneMap = graph.addNode("ToneMap", "lit_sphere_tonemap");
        toneMap.setParam("exposure_mode", "manual");
        toneMap.setParam("operator", "clamp");
        graph.connect("lit_sphere.color", "lit_sphere_tonemap.color");
    }
    if (wanted("cavity")) {
        graph.addNode("ScreenCavity", "cavity");
        for (const char* slot : {"normal", "depth"}) graph.connect(std::string("gbuffer.") + slot, std::string("cavity.") + slot);
        graph.connect("unwarped.color", "cavity.color");
        addPanelToneMap(graph, "cavity", "cavity.color");
    }
}

}  // namespace lw::cli
