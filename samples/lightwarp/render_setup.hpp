#pragma once
// What `render`, `profile`, `gallery` and `view` share: the scene, environment, camera and graph
// built from the common command-line options.
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "lightwarp/camera.hpp"
#include "lightwarp/context.hpp"
#include "lightwarp/environment_map.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/gpu_scene.hpp"
#include "lightwarp/node_graph.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/scene.hpp"
#include "lightwarp/shader.hpp"
#include "options.hpp"
#include "techniques.hpp"

namespace lw::cli {

// Options every rendering command takes (see sceneOptionsHelp): with values, and flags.
std::set<std::string> sceneValueOptions();
std::set<std::string> sceneFlags();
extern const char* const sceneOptionsHelp;

// The warp normalizes curvature by the analysis scale: a WarpedLighting node fed by a
// ShapeAnalysis node takes that node's scale unless `<lighting>.scale` is in `explicitParams`,
// and a RadianceScaling node its `analysis_scale` likewise
// (the "node.param" names the user set: `--set`, RenderSetup::setParam). True when the graph
// must be rebuilt.
bool followAnalysisScale(NodeGraph& nodes, const std::set<std::string>& explicitParams);
// --eye, --target, --fov and --ortho-height; throws lw::Error naming the option.
CameraOverrides parseCameraOverrides(const OptionReader& options);
// A model's up axis, "y" (false) or "z" (true: RenderSetup::zUp); throws lw::Error naming
// `option` (for example "--up" or "--up bust.glb=x") otherwise.
bool parseZUp(const std::string& axis, const std::string& option);

// What a host program gives besides the options: the viewer's window surface, the Python
// module's arrays, graph and parameter values (docs/python.md), its installed shaders.
struct HostInputs {
    ContextOptions context;      // instance extensions and surface; device and validation come from the options
    std::optional<Scene> model;  // instead of --model; modelName labels it
    std::string modelName = "mesh";
    std::optional<ImageRGBA32F> environment;  // a lat-long map instead of --env
    std::string environmentName = "array";
    std::optional<NodeGraph> graph;  // instead of --graph
    // "node.param" = value, applied after the options' --set, as --set assignments are: a
    // string as its text, anything else as JSON.
    std::vector<std::pair<std::string, nlohmann::json>> params;
    std::vector<std::filesystem::path> shaderPaths = packageShaderPaths();
    // The host chooses `auto` strengths before rendering (chooseStrengths: render, gallery, the
    // Python module); elsewhere a strength set to `auto` is an error naming it.
    bool choosesAutoStrengths = false;
};

struct RenderSetup {
    std::unique_ptr<Context> context;
    std::unique_ptr<ShaderCompiler> compiler;
    std::unique_ptr<GpuScene> scene;
    std::unique_ptr<EnvironmentMap> environment;
    NodeGraph nodes;
    FrameInputs inputs;
    uint32_t width = 800, height = 600;
    std::string modelName;
    Camera::Projection projection = Camera::Projection::Perspective;
    CameraOverrides cameraOverrides;
    // The models are modelled with +Z up (`--up z`): setModel turns them to +Y up.
    bool zUp = false;
    // How models are loaded (`--no-vertex-colors`), for every model: later ones included.
    ModelOptions modelOptions;
    // A comparison is fair only under the same light: in the default graph its Shade nodes (the
    // unwarped baseline "unwarped", the `radiance_scaling_per_light` technique's) take every
    // shading parameter of the warped node ("lighting": lights, env_*, material, ...), at
    // start-up and on every setParam, but those set on them explicitly (explicitParams:
    // `--set unwarped.<param>=`, setParam on "unwarped") and those that make a technique's
    // enhancement or read their analysis (notFollowedParam: the radiance scaling's,
    // target_contrast, scale). False for a graph of the user's.
    bool lightingFollowers = false;
    // The techniques compared side by side (`--techniques`, `--compare`: techniques.hpp), in
    // panel order; empty when nothing is compared.
    std::vector<const Technique*> techniques;
    // The techniques whose strength is `auto` (`--set lighting.strength=auto`, `--matched`),
    // chosen for the view to reach targetContrast before rendering (matched_strength.hpp).
    std::vector<const Technique*> autoStrengths;
    double targetContrast = kDefaultTargetContrast;
    // `--compensate-luminance`: an auto strength seeks the target gain alone, and its panel's
    // ToneMap then offsets the unwarped exposure by -log2(luminance ratio), so that the panel
    // shows the technique at the unwarped image's mean luminance (matched_strength.hpp).
    bool compensateLuminance = false;
    // The "node.param" names set explicitly (--set, setParam): followAnalysisScale spares them.
    std::set<std::string> explicitParams;
    // The graph records only the passes whose inputs changed (RenderGraph::setCaching): with a
    // still camera the G-buffer and the analysis run once. Off (`--no-cache`), every pass runs
    // every frame and their memory may alias.
    bool passCache = true;

    // Builds everything from the options and what the host gives; bad input throws lw::Error
    // naming the option.
    static RenderSetup fromOptions(const OptionReader& options, bool validation, HostInputs host = {});
    // Replaces the model (turned to +Y up when zUp) and frames the camera on it (with the
    // options' overrides). No frame that draws the previous model may still be in flight.
    void setModel(Scene model, std::string name);
    // (Re)declares the node graph's passes into `graph` at the chosen resolution.
    void build(RenderGraph& graph) const;
    // Node::setParam / setParamFromText of `node`, and while lightingFollowers the same value on
    // the Shade nodes when `node` is "lighting" (a parameter of theirs set here is pinned from
    // then on); a node reading an analysis' curvature follows its scale (followAnalysisScale).
    // True when the graph must be rebuilt.
    bool setParam(const std::string& node, const std::string& param, const nlohmann::json& value);
    // Adds `technique` to autoStrengths (once); throws lw::Error when the graph lacks its node.
    void addAutoStrength(const Technique& technique);
    // A host's parameter change: "auto" for a technique's strength adds it to autoStrengths;
    // anything else is setParam (a string as setParamFromText's text) and ends that strength's
    // auto. True when the graph must be rebuilt.
    bool setParamOrAuto(const std::string& node, const std::string& param, const nlohmann::json& value);
    bool setParamFromText(const std::string& node, const std::string& param, const std::string& text);

private:
    // After `node`.`param` was set: the rules above. True when the graph must be rebuilt.
    bool afterParamSet(const std::string& node, const std::string& param);
    // The lighting followers' rule alone. True when the graph must be rebuilt.
    bool followLighting(const std::string& node, const std::string& param);
};

}  // namespace lw::cli
