#pragma once
// The one lighting pass behind the Shade and WarpedLighting nodes (docs/lighting.md):
// shaders/lighting.comp over the G-buffer, with the curvature-driven warp on or off. Both
// nodes own a LightingPass and forward their setup to it; Shade is WarpedLighting with
// warping off, so both run the same shader and the same code path.
#include <string>

#include <glm/glm.hpp>

#include "lighting_blocks.hpp"
#include "lighting_node_settings.hpp"
#include "lighting_resources.hpp"
#include "lightwarp/environment_lights.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/lighting_types.hpp"
#include "lightwarp/node.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {

// The light in the view space of `view` (the camera's world-to-view matrix).
GpuLight toViewSpace(const WorldLight& light, const glm::mat4& view);
// An environment light as the pass appends it: directional, times `intensity` (env_intensity),
// with its cluster's spread.
GpuLight toViewSpace(const EnvironmentLight& light, float intensity, const glm::mat4& view);

// The node's settings (parsed when a parameter is set) and its resources (LightingResources),
// and the pass they declare.
class LightingPass {
public:
    // `warping`: WarpedLighting's pass (its warp parameters, its curvature input), else Shade's.
    explicit LightingPass(bool warping) : warping_(warping) {}

    // Declares the pass reading setup.input("normal" | "depth" | "albedo"), and
    // setup.input("curvature") when warping, scaling or mixing a lit-sphere pair (an lw::Error naming the node when Shade's
    // optional input is then unconnected), and writing setup.output("color"). The settings
    // are read when the pass records, so a parameter that changes no resource needs no rebuild.
    void setup(NodeSetup& setup, const Node& node);
    // The owning node's Node::parameterSet: parses the settings anew.
    void parameterSet(const Node& node) { settings_ = lightingNodeSettings(node, warping_); }
    // The owning node's Node::changesGraph: also `exponent`, when it moves the control variate to
    // another map (controlExponent) than the graph was set up with, and `env_samples` and
    // `scaling`, when they turn the environment term or the radiance scaling on or off (the
    // shader variant has it or not).
    bool changesGraph(const ParamInfo& param) const;

private:
    // What one build declared: the resources it binds, the graph's handles of its images and
    // what the record reads of the frame and the node.
    struct Build {
        LightingResources::Bindings bound;
        ImageHandle normal, depth, albedo, curvature;
        ImageHandle environment, residual, filtered, residualFiltered;
        // The color, which is also the accumulation's running mean: a graph history
        // (TransientImageDesc::keepContent), read back by the next frame.
        ImageHandle output;
        ImageHandle litSphere;         // the lit_sphere material's picture; none for the others
        ImageHandle litSphereConcave;  // its pair's concave picture; none without the pair
        const FrameInputs* inputs = nullptr;
        std::string nodeLabel;
    };
    // Writes the frame's data (the header, the lights, the sample pool) with the current
    // settings and dispatches the shader.
    void record(PassContext& ctx, const Build& build);

    const bool warping_;
    LightingNodeSettings settings_;
    int controlExponent_ = -1;  // the bindings' controlExponent of the last setup (-1: none yet)
    bool environment_ = false;  // the last setup's variant has the environment term (env_samples > 0)
    bool scaling_ = false;      // the last setup's variant scales radiance per light (scaling > 0)
    LightingResources resources_;
};

}  // namespace lw
