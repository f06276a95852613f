#include "render_setup.hpp"

#include "default_graph.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/scene.hpp"
#include "matched_strength.hpp"
#include "techniques.hpp"
#include "validation_gate.hpp"

#include <algorithm>

namespace lw::cli {
namespace {

// What the lighting followers keep as their own: what makes a technique's enhancement (the
// radiance scaling's, so that the unwarped image stays unscaled, and each strength node's target)
// and the curvature's scale, which a reader takes from its analysis (followAnalysisScale).
bool notFollowedParam(const std::string& param) {
    return param == "scaling" || param == "scaling_invert" || param == "target_contrast" || param == "scale";
}

// "node.param" of an assignment "node.param=value" (the whole text when it has no '=').
std::string assignedName(const std::string& assignment) { return assignment.substr(0, assignment.find('=')); }

}  // namespace

const char* const sceneOptionsHelp =
    "  --model FILE|sphere|cylinder|torus|bumpy|default   .gltf/.glb/.ply/.obj/.stl file or built-in model\n"
    "                        (default: default)\n"
    "  --no-vertex-colors    ignore PLY/OBJ vertex colours (default: they are the albedo)\n"
    "  --env FILE            lat-long environment map (.hdr, .exr, .png...); default: procedural sky\n"
    "  --width W --height H  resolution (default 800x600)\n"
    "  --camera perspective|ortho, --eye x,y,z, --target x,y,z, --fov DEG, --ortho-height H\n"
    "  --up y|z              the model's up axis (default y, as glTF says); z: turned to +Y up\n"
    "  --graph FILE.json     node graph (default: the built-in lightwarp graph, `lightwarp graph --json`)\n"
    "  --set node.param=value   set a node parameter (repeatable)\n"
    "  --device NAME         Vulkan device (or LIGHTWARP_DEVICE)\n";

std::set<std::string> sceneFlags() { return {"--no-vertex-colors"}; }

std::set<std::string> sceneValueOptions() {
    return {"--model", "--env",          "--width", "--height", "--camera", "--eye", "--target",
            "--fov",   "--ortho-height", "--graph", "--set",    "--device", "--up"};
}

bool followAnalysisScale(NodeGraph& nodes, const std::set<std::string>& explicitParams) {
    bool rebuild = false;
    for (const Connection& connection : nodes.connections()) {
        if (connection.to.slot != "curvature") continue;
        Node& reader = nodes.node(connection.to.node);
        const Node& analysis = nodes.node(connection.from.node);
        if (analysis.typeInfo().type != "ShapeAnalysis") continue;
        const std::string& type = reader.typeInfo().type;
        const char* param = type == "WarpedLighting" || type == "Shade" ? "scale"
                            : type == "RadianceScaling"                 ? "analysis_scale"
                                                                        : nullptr;
        if (param && !explicitParams.contains(reader.name() + "." + param))
            rebuild = reader.setParam(param, analysis.params().at("scale")) || rebuild;
    }
    return rebuild;
}

bool parseZUp(const std::string& axis, const std::string& option) {
    if (axis != "y" && axis != "z") throw Error(option + ": the model's up axis must be y or z, got '" + axis + "'");
    return axis == "z";
}

CameraOverrides parseCameraOverrides(const OptionReader& options) {
    CameraOverrides overrides;
    if (const auto eye = options.value("--eye")) overrides.eye = parseVec3(*eye, "--eye");
    if (const auto target = options.value("--target")) overrides.target = parseVec3(*target, "--target");
    auto positiveFloat = [&](const char* name) -> std::optional<float> {
        const auto text = options.value(name);
        if (!text) return std::nullopt;
        char* end = nullptr;
        const float value = std::strtof(text->c_str(), &end);
        if (text->empty() || *end != '\0' || !(value > 0.0f) || !std::isfinite(value))
            throw Error(std::string(name) + " needs a positive number, got '" + *text + "'");
        return value;
    };
    overrides.fovYDegrees = positiveFloat("--fov");
    overrides.orthoHeight = positiveFloat("--ortho-height");
    if (overrides.fovYDegrees && *overrides.fovYDegrees >= 180.0f) throw Error("--fov must be below 180 degrees");
    return overrides;
}

RenderSetup RenderSetup::fromOptions(const OptionReader& options, bool validation, HostInputs host) {
    RenderSetup setup;
    setup.width = options.positiveInt("--width", 800);
    setup.height = options.positiveInt("--height", 600);

    const std::string projection = options.value("--camera", "perspective");
    if (projection != "perspective" && projection != "ortho")
        throw Error("--camera must be perspective or ortho, got '" + projection + "'");
    setup.projection = projection == "ortho" ? Camera::Projection::Orthographic : Camera::Projection::Perspective;
    setup.zUp = parseZUp(options.value("--up", "y"), "--up");

    // Parse every file and option before touching the GPU: bad input fails fast.
    const bool ownGraph = options.value("--graph") || host.graph;
    setup.nodes = host.graph                 ? std::move(*host.graph)
                  : options.value("--graph") ? NodeGraph::load(*options.value("--graph"))
                                             : defaultGraph();
    // The techniques' nodes come first, so that --set reaches them too.
    const auto techniqueList = options.value("--techniques");
    if (techniqueList || options.flag("--compare")) {
        if (ownGraph)
            throw Error(std::string(techniqueList ? "--techniques" : "--compare") +
                        " needs the built-in graph (it adds its technique nodes to it)");
        setup.techniques = parseTechniques(techniqueList.value_or(kDefaultTechniques), "--techniques");
        addTechniques(setup.nodes, setup.techniques);
    }
    // A strength set to `auto` is chosen before rendering (matched_strength.hpp).
    const auto takeAutoStrength = [&](const std::string& assignment) {
        const Technique* technique = autoStrengthTechnique(assignment);
        if (!technique) return false;
        if (!host.choosesAutoStrengths)
            throw Error(assignment + ": this command does not choose auto strengths (render, gallery and the Python module do)");
        setup.addAutoStrength(*technique);
        return true;
    };
    setup.compensateLuminance = options.flag("--compensate-luminance");
    if (options.flag("--matched")) {
        if (setup.techniques.empty()) throw Error("--matched needs --compare or --techniques");
        for (const Technique* technique : setup.techniques)
            if (technique->strengthNode)
                takeAutoStrength(std::string(technique->strengthNode) + "." + technique->strengthParams[0] + "=auto");
    }
    // --target-contrast is every strength node's target_contrast; --set may then change one.
    if (const auto target = options.value("--target-contrast")) {
        setup.targetContrast = parseTargetContrast(*target);
        for (const Technique& technique : cli::techniques())
            if (Node* node = technique.strengthNode ? setup.nodes.findNode(technique.strengthNode) : nullptr)
                node->setParam("target_contrast", setup.targetContrast);
    }
    for (const std::string& assignment : options.values("--set")) {
        if (!takeAutoStrength(assignment)) setup.nodes.setParam(assignment, "");
        setup.explicitParams.insert(assignedName(assignment));
    }
    for (const auto& [name, value] : host.params) {
        if (value.is_string() && takeAutoStrength(name + "=" + value.get<std::string>())) {
            setup.explicitParams.insert(name);
            continue;
        }
        const SlotRef ref = SlotRef::parse(name, "parameter");
        Node& node = setup.nodes.node(ref.node);
        if (value.is_string())
            node.setParamFromText(ref.slot, value.get<std::string>());  // as --set reads it
        else
            node.setParam(ref.slot, value);
        setup.explicitParams.insert(name);
    }
    if (setup.compensateLuminance && setup.autoStrengths.empty())
        throw Error("--compensate-luminance needs --matched or an auto strength (--set NODE.PARAM=auto)");
    followAnalysisScale(setup.nodes, setup.explicitParams);
    if (!ownGraph) {
        setup.lightingFollowers = true;
        for (const ParamInfo& param : setup.nodes.node("unwarped").typeInfo().params)
            setup.followLighting("lighting", param.name);
    }
    const std::string modelName = host.model ? host.modelName : options.value("--model", "default");
    setup.modelOptions.vertexColors = !options.flag("--no-vertex-colors");
    Scene scene = host.model ? std::move(*host.model) : loadModel(modelName, printDiagnostic, setup.modelOptions);

    ContextOptions contextOptions = gatedContextOptions(options.value("--device", ""), validation);
    contextOptions.instanceExtensions = host.context.instanceExtensions;
    contextOptions.createSurface = host.context.createSurface;
    setup.context = std::make_unique<Context>(contextOptions);
    const uint32_t largestSide = setup.context->properties().limits.maxImageDimension2D;
    if (setup.width > largestSide || setup.height > largestSide)
        throw Error("--width/--height " + std::to_string(setup.width) + "x" + std::to_string(setup.height) +
                    ": over the device's largest image side, " + std::to_string(largestSide) + " (maxImageDimension2D of " +
                    setup.context->properties().deviceName + ")");
    setup.compiler = std::make_unique<ShaderCompiler>(ShaderCompiler::fromEnvironment(host.shaderPaths));
    if (host.environment)
        setup.environment =
            std::make_unique<EnvironmentMap>(*setup.context, *setup.compiler, std::move(*host.environment), host.environmentName);
    else if (const auto env = options.value("--env"))
        setup.environment = EnvironmentMap::load(*setup.context, *setup.compiler, *env);
    else
        setup.environment = EnvironmentMap::proceduralSky(*setup.context, *setup.compiler);

    setup.cameraOverrides = parseCameraOverrides(options);
    setup.inputs.environment = setup.environment.get();
    setup.setModel(std::move(scene), modelName);
    return setup;
}

void RenderSetup::setModel(Scene model, std::string name) {
    if (zUp) turnZUpToYUp(model);
    scene = std::make_unique<GpuScene>(*context, model);
    inputs.scene = scene.get();
    inputs.camera = frameBounds(model.bounds, projection, float(width) / float(height));
    applyOverrides(inputs.camera, cameraOverrides);
    modelName = std::move(name);
}

void RenderSetup::build(RenderGraph& graph) const {
    graph.setOutputExtent({width, height});
    graph.setCaching(passCache);
    nodes.build(graph, *context, *compiler, inputs);
}

void RenderSetup::addAutoStrength(const Technique& technique) {
    nodes.node(technique.strengthNode);  // a technique not compared has no node: the error names it
    if (std::find(autoStrengths.begin(), autoStrengths.end(), &technique) == autoStrengths.end())
        autoStrengths.push_back(&technique);
}

bool RenderSetup::setParamOrAuto(const std::string& node, const std::string& param, const nlohmann::json& value) {
    if (value.is_string())
        if (const Technique* technique = autoStrengthTechnique(node + "." + param + "=" + value.get<std::string>())) {
            addAutoStrength(*technique);
            return false;
        }
    // A value for an auto strength ends its auto.
    std::erase_if(autoStrengths, [&](const Technique* technique) {
        return technique->strengthNode == node &&
               std::any_of(technique->strengthParams.begin(), technique->strengthParams.end(),
                           [&](const char* strength) { return strength && param == strength; });
    });
    return value.is_string() ? setParamFromText(node, param, value.get<std::string>()) : setParam(node, param, value);
}

bool RenderSetup::setParam(const std::string& node, const std::string& param, const nlohmann::json& value) {
    const bool rebuild = nodes.node(node).setParam(param, value);
    return afterParamSet(node, param) || rebuild;
}

bool RenderSetup::setParamFromText(const std::string& node, const std::string& param, const std::string& text) {
    const bool rebuild = nodes.node(node).setParamFromText(param, text);
    return afterParamSet(node, param) || rebuild;
}

bool RenderSetup::afterParamSet(const std::string& node, const std::string& param) {
    explicitParams.insert(node + "." + param);
    bool rebuild = followLighting(node, param);
    if (param == "scale" && nodes.node(node).typeInfo().type == "ShapeAnalysis")
        rebuild = followAnalysisScale(nodes, explicitParams) || rebuild;
    return rebuild;
}

bool RenderSetup::followLighting(const std::string& node, const std::string& param) {
    if (!lightingFollowers || node != "lighting" || notFollowedParam(param)) return false;
    const nlohmann::json& value = nodes.node("lighting").params().at(param);
    bool rebuild = false;
    for (const std::unique_ptr<Node>& follower : nodes.nodes())
        if (follower->typeInfo().type == "Shade" && follower->typeInfo().param(param) &&
            !explicitParams.contains(follower->name() + "." + param))
            rebuild = follower->setParam(param, value) || rebuild;
    return rebuild;
}

}  // namespace lw::cli
