#include "host_gbuffer.hpp"

#include <array>
#include <cstring>

#include "lightwarp/scene.hpp"
#include "lightwarp/shader.hpp"

namespace host {

namespace {

constexpr VkImageUsageFlags kImportedUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                                             VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;

struct HostVertex {
    glm::vec3 position;
    glm::vec3 normal;
    glm::vec4 albedoRoughness;
};

struct CameraConstants {
    glm::mat4 view, projection;
};

VkShaderModule createModule(VkDevice device, const std::vector<uint32_t>& spirv) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = spirv.size() * sizeof(uint32_t);
    info.pCode = spirv.data();
    VkShaderModule module = VK_NULL_HANDLE;
    check(vkCreateShaderModule(device, &info, nullptr, &module), "vkCreateShaderModule");
    return module;
}

// Every frame clears the attachments, so their previous contents are discarded (UNDEFINED).
// The source stage chains after the graph's final barrier of the previous frame, whose
// destination is the attachment stage: its reads of the images come first.
VkImageMemoryBarrier2 toAttachment(const Image& image, bool depth) {
    VkImageMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    const VkPipelineStageFlags2 stages =
        depth ? VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT
              : VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
    barrier.srcStageMask = stages;
    barrier.srcAccessMask = depth ? VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT : VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
    barrier.dstStageMask = stages;
    barrier.dstAccessMask = depth ? VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT
                                  : VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
    barrier.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    barrier.newLayout = depth ? VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL : VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    barrier.srcQueueFamilyIndex = barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = image.image;
    barrier.subresourceRange = {VkImageAspectFlags(depth ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT), 0, 1, 0, 1};
    return barrier;
}

VkRenderingAttachmentInfo cleared(const Image& image, VkImageLayout layout, VkClearValue clear) {
    VkRenderingAttachmentInfo attachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    attachment.imageView = image.view;
    attachment.imageLayout = layout;
    attachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    attachment.clearValue = clear;
    return attachment;
}

}  // namespace

GBufferTargets::GBufferTargets(const Device& device, uint32_t width, uint32_t height)
    : normal(device, width, height, VK_FORMAT_R16G16B16A16_SFLOAT, kImportedUsage),
      depth(device, width, height, VK_FORMAT_R32_SFLOAT, kImportedUsage),
      // sRGB-encoded 8 bits, as lightwarp's GBuffer node holds it (its readers sample it, decoded);
      // no storage use, which sRGB formats rarely support.
      albedo(device, width, height, VK_FORMAT_R8G8B8A8_SRGB, kImportedUsage & ~VkImageUsageFlags(VK_IMAGE_USAGE_STORAGE_BIT)),
      zbuffer(device, width, height, VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT) {}

GBufferRenderer::GBufferRenderer(const Device& device, lw::ShaderCompiler& compiler, const lw::Scene& scene)
    : device_(device.device) {
    std::vector<HostVertex> vertices;
    std::vector<uint32_t> indices;
    for (const lw::Mesh& mesh : scene.meshes) {
        const lw::Material& material = scene.materials.at(mesh.material);
        draws_.push_back(
            {uint32_t(indices.size()), uint32_t(mesh.indices.size()), int32_t(vertices.size()), material.doubleSided});
        for (const lw::Vertex& v : mesh.vertices)
            vertices.push_back({v.position, v.normal, glm::vec4(glm::vec3(material.baseColorFactor), material.roughness)});
        indices.insert(indices.end(), mesh.indices.begin(), mesh.indices.end());
    }
    vertices_ = std::make_unique<Buffer>(device, vertices.size() * sizeof(HostVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    std::memcpy(vertices_->mapped, vertices.data(), vertices_->size);
    indices_ = std::make_unique<Buffer>(device, indices.size() * sizeof(uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    std::memcpy(indices_->mapped, indices.data(), indices_->size);

    const VkPushConstantRange pushRange{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(CameraConstants)};
    VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layoutInfo.pushConstantRangeCount = 1;
    layoutInfo.pPushConstantRanges = &pushRange;
    check(vkCreatePipelineLayout(device_, &layoutInfo, nullptr, &layout_), "vkCreatePipelineLayout");

    const VkShaderModule vertex = createModule(device_, compiler.compile("host_gbuffer.vert").spirv);
    const VkShaderModule fragment = createModule(device_, compiler.compile("host_gbuffer.frag").spirv);
    const std::array<VkPipelineShaderStageCreateInfo, 2> stages{
        VkPipelineShaderStageCreateInfo{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0,
                                        VK_SHADER_STAGE_VERTEX_BIT, vertex, "main"},
        VkPipelineShaderStageCreateInfo{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0,
                                        VK_SHADER_STAGE_FRAGMENT_BIT, fragment, "main"}};
    const VkVertexInputBindingDescription binding{0, sizeof(HostVertex), VK_VERTEX_INPUT_RATE_VERTEX};
    const std::array<VkVertexInputAttributeDescription, 3> attributes{
        VkVertexInputAttributeDescription{0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(HostVertex, position)},
        VkVertexInputAttributeDescription{1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(HostVertex, normal)},
        VkVertexInputAttributeDescription{2, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(HostVertex, albedoRoughness)}};
    VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vertexInput.vertexBindingDescriptionCount = 1;
    vertexInput.pVertexBindingDescriptions = &binding;
    vertexInput.vertexAttributeDescriptionCount = uint32_t(attributes.size());
    vertexInput.pVertexAttributeDescriptions = attributes.data();
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth.depthTestEnable = VK_TRUE;
    depth.depthWriteEnable = VK_TRUE;
    depth.depthCompareOp = VK_COMPARE_OP_LESS;
    std::array<VkPipelineColorBlendAttachmentState, 3> blend{};
    for (auto& attachment : blend) attachment.colorWriteMask = 0xF;
    VkPipelineColorBlendStateCreateInfo blending{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blending.attachmentCount = uint32_t(blend.size());
    blending.pAttachments = blend.data();
    const std::array<VkDynamicState, 3> dynamic{VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR, VK_DYNAMIC_STATE_CULL_MODE};
    VkPipelineDynamicStateCreateInfo dynamicState{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamicState.dynamicStateCount = uint32_t(dynamic.size());
    dynamicState.pDynamicStates = dynamic.data();
    const std::array<VkFormat, 3> colorFormats{VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32_SFLOAT, VK_FORMAT_R8G8B8A8_SRGB};
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = uint32_t(colorFormats.size());
    rendering.pColorAttachmentFormats = colorFormats.data();
    rendering.depthAttachmentFormat = VK_FORMAT_D32_SFLOAT;

    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    info.pNext = &rendering;
    info.stageCount = uint32_t(stages.size());
    info.pStages = stages.data();
    info.pVertexInputState = &vertexInput;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewport;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = &depth;
    info.pColorBlendState = &blending;
    info.pDynamicState = &dynamicState;
    info.layout = layout_;
    const VkResult result = vkCreateGraphicsPipelines(device_, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline_);
    vkDestroyShaderModule(device_, vertex, nullptr);
    vkDestroyShaderModule(device_, fragment, nullptr);
    check(result, "vkCreateGraphicsPipelines");
}

GBufferRenderer::~GBufferRenderer() {
    vkDestroyPipeline(device_, pipeline_, nullptr);
    vkDestroyPipelineLayout(device_, layout_, nullptr);
}

void GBufferRenderer::record(VkCommandBuffer cmd, const GBufferTargets& targets, const glm::mat4& view,
                             const glm::mat4& projection) const {
    const std::array<VkImageMemoryBarrier2, 4> barriers{toAttachment(targets.normal, false), toAttachment(targets.depth, false),
                                                        toAttachment(targets.albedo, false), toAttachment(targets.zbuffer, true)};
    VkDependencyInfo dependency{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dependency.imageMemoryBarrierCount = uint32_t(barriers.size());
    dependency.pImageMemoryBarriers = barriers.data();
    vkCmdPipelineBarrier2(cmd, &dependency);

    const VkClearValue zero{.color = {{0.0f, 0.0f, 0.0f, 0.0f}}};
    const std::array<VkRenderingAttachmentInfo, 3> colors{
        cleared(targets.normal, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, zero),
        cleared(targets.depth, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, zero),
        cleared(targets.albedo, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, zero)};
    const VkRenderingAttachmentInfo depth =
        cleared(targets.zbuffer, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, VkClearValue{.depthStencil = {1.0f, 0}});
    VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = {{0, 0}, {targets.normal.width, targets.normal.height}};
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = uint32_t(colors.size());
    rendering.pColorAttachments = colors.data();
    rendering.pDepthAttachment = &depth;
    vkCmdBeginRendering(cmd, &rendering);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
    const VkViewport viewportRect{0, 0, float(targets.normal.width), float(targets.normal.height), 0, 1};
    const VkRect2D scissor{{0, 0}, {targets.normal.width, targets.normal.height}};
    vkCmdSetViewport(cmd, 0, 1, &viewportRect);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    const CameraConstants constants{view, projection};
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof constants, &constants);
    const VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &vertices_->buffer, &offset);
    vkCmdBindIndexBuffer(cmd, indices_->buffer, 0, VK_INDEX_TYPE_UINT32);
    for (const Draw& draw : draws_) {
        // glTF: back faces of materials that are not doubleSided are culled.
        vkCmdSetCullMode(cmd, draw.doubleSided ? VK_CULL_MODE_NONE : VK_CULL_MODE_BACK_BIT);
        vkCmdDrawIndexed(cmd, draw.indexCount, 1, draw.firstIndex, draw.vertexOffset, 0);
    }
    vkCmdEndRendering(cmd);
}

}  // namespace host
