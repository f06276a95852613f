#pragma once
// One screen-space node (ScreenCavity, RadianceScaling) on uploaded G-buffer and colour images,
// run with one set of parameters after another and its `color` output read back: the GPU side
// of the tests that compare such a node with a double-precision formula.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "lightwarp/context.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/node.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/resources.hpp"
#include "lightwarp/shader.hpp"

namespace lw::test {

// The RGBA32F image `resource` of a graph that has run, a texel a pixel.
std::vector<glm::vec4> readTexels(const Context& context, const RenderGraph& graph, const std::string& resource);

// The G-buffer a screen-space node samples, row 0 at the top: normal.xyz and coverage (.w),
// uploaded as RGBA16F, and the linear depth, as R32F. Converts from a reference::GBufferView;
// a template because this library does not see the reference's headers.
struct ScreenGBuffer {
    template <class GBuffer>
    ScreenGBuffer(const GBuffer& g) : width(g.width), height(g.height), normalCoverage(g.normalCoverage), depth(g.depth) {}
    uint32_t width, height;
    std::span<const glm::vec4> normalCoverage;
    std::span<const float> depth;
};

// A further input of the node, uploaded as RGBA32F under `resource` and connected to `slot`.
struct ScreenImage {
    std::string slot, resource;
    std::span<const glm::vec4> texels;
};

// A buffer input of the node (a ToneMap's exposure record, say), uploaded as a storage buffer
// under `resource` and connected to `slot`.
struct ScreenBuffer {
    std::string slot, resource;
    std::span<const std::byte> bytes;
};

// The node `type` named `name`, its `normal` and `depth` slots connected to gbuffer.normal and
// gbuffer.depth, each of `images` and `buffers` to its resource, any other slot left
// unconnected; `setupParams` are set before its setup (those that change its passes).
class ScreenNodeRun {
public:
    ScreenNodeRun(Context& context, ShaderCompiler& compiler, const std::string& type, const std::string& name,
                  const ScreenGBuffer& gbuffer, const std::vector<ScreenImage>& images,
                  const nlohmann::json& setupParams = nlohmann::json::object(), const std::vector<ScreenBuffer>& buffers = {});

    // Sets `params` and runs a frame: parameters that are push constants apply without a
    // recompile, so one graph serves every set.
    std::vector<glm::vec4> run(const nlohmann::json& params);

private:
    Context& context_;
    RenderGraph graph_;
    Image normal_, depth_;
    std::vector<Image> images_;
    std::vector<Buffer> buffers_;
    FrameInputs inputs_;
    std::unique_ptr<Node> node_;
    std::string output_;  // the node's `color`
};

}  // namespace lw::test
