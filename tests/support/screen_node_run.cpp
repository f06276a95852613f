#include "screen_node_run.hpp"

#include <map>

#include <glm/gtc/packing.hpp>

#include "lightwarp/readback.hpp"

namespace lw::test {
namespace {

ImageDesc imageInfo(const ScreenGBuffer& g, VkFormat format) {
    return {g.width, g.height, format, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT};
}

}  // namespace

std::vector<glm::vec4> readTexels(const Context& context, const RenderGraph& graph, const std::string& resource) {
    const ImageRGBA32F image = readImageRGBA32F(context, graph.image(resource), graph.finalLayout(resource));
    std::vector<glm::vec4> texels;
    for (size_t t = 0; t < image.texels.size(); t += 4)
        texels.emplace_back(image.texels[t], image.texels[t + 1], image.texels[t + 2], image.texels[t + 3]);
    return texels;
}

ScreenNodeRun::ScreenNodeRun(Context& context, ShaderCompiler& compiler, const std::string& type, const std::string& name,
                             const ScreenGBuffer& gbuffer, const std::vector<ScreenImage>& images,
                             const nlohmann::json& setupParams, const std::vector<ScreenBuffer>& buffers)
    : context_(context),
      graph_(context),
      normal_(context, imageInfo(gbuffer, VK_FORMAT_R16G16B16A16_SFLOAT), "gbuffer.normal"),
      depth_(context, imageInfo(gbuffer, VK_FORMAT_R32_SFLOAT), "gbuffer.depth"),
      node_(NodeRegistry::instance().create(type, name)) {
    std::vector<uint64_t> packed;
    for (const glm::vec4& n : gbuffer.normalCoverage) packed.push_back(glm::packHalf4x16(n));
    uploadImage(context, normal_, asBytes(packed), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    uploadImage(context, depth_, std::as_bytes(gbuffer.depth), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    const ExternalState sampled{VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    graph_.setOutputExtent({gbuffer.width, gbuffer.height});
    graph_.importImage("gbuffer.normal", normal_, sampled, sampled);
    graph_.importImage("gbuffer.depth", depth_, sampled, sampled);
    std::map<std::string, std::string> resources{{"normal", "gbuffer.normal"}, {"depth", "gbuffer.depth"}};
    images_.reserve(images.size());  // imported images must not move
    for (const ScreenImage& input : images) {
        const Image& image = images_.emplace_back(context, imageInfo(gbuffer, VK_FORMAT_R32G32B32A32_SFLOAT), input.resource);
        uploadImage(context, image, std::as_bytes(input.texels), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
        graph_.importImage(input.resource, image, sampled, sampled);
        resources[input.slot] = input.resource;
    }
    buffers_.reserve(buffers.size());
    for (const ScreenBuffer& input : buffers) {
        const Buffer& buffer = buffers_.emplace_back(
            context, BufferDesc{input.bytes.size(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT},
            input.resource);
        uploadBuffer(context, buffer, input.bytes);
        const ExternalState read{VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT,
                                 VK_IMAGE_LAYOUT_UNDEFINED};
        graph_.importBuffer(input.resource, buffer, read, read);
        resources[input.slot] = input.resource;
    }
    for (const auto& [param, value] : setupParams.items()) node_->setParam(param, value);
    NodeSetup setup(graph_, context, compiler, inputs_, node_->name(), [&resources](const std::string& slot) {
        const auto connected = resources.find(slot);
        return connected == resources.end() ? std::string() : connected->second;
    });
    node_->setup(setup);
    output_ = setup.output("color");
    graph_.markOutput(output_);
    graph_.compile();
}

std::vector<glm::vec4> ScreenNodeRun::run(const nlohmann::json& params) {
    for (const auto& [name, value] : params.items()) node_->setParam(name, value);
    graph_.executeAndWait();
    return readTexels(context_, graph_, output_);
}

}  // namespace lw::test
