#include "gbuffer.hpp"

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include <glm/glm.hpp>

#include "lightwarp/context.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/gpu_scene.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/state_hash.hpp"

namespace lw {

namespace {

// Push constants of shaders/gbuffer.vert and .frag.
struct CameraConstants {
    glm::mat4 view;
    glm::mat4 projection;
};
HostBlockLayouts gbufferLayouts() {
    return {LW_HOST_LAYOUT(CameraConstants, view, projection),
            {{"Materials", HostLayout{"GpuMaterial buffer", 0, {}}.runtimeArray("materials", 0, gpuMaterialLayout())}}};
}

VkRenderingAttachmentInfo clearedAttachment(VkImageView view, VkImageLayout layout, VkClearValue clear) {
    VkRenderingAttachmentInfo attachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    attachment.imageView = view;
    attachment.imageLayout = layout;
    attachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    attachment.clearValue = clear;
    return attachment;
}

// In the order of the `cull` parameter's choices.
enum class CullRule { Material, None, Back };

void drawScene(VkCommandBuffer cmd, DescriptorArena& arena, const GraphicsPipeline& pipeline, const GpuScene& scene,
               const Camera& camera, const ImageWindow& window, Extent extent, CullRule rule) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline.handle());
    // A tile of a larger image sees the image's projection through a viewport shifted by whole
    // pixels: the rasterizer samples the same pixel centres as for the whole image.
    const glm::uvec2 image = window.image({extent.width, extent.height});
    const VkViewport viewport{-float(window.origin.x), -float(window.origin.y), float(image.x), float(image.y), 0, 1};
    const VkRect2D scissor{{0, 0}, {extent.width, extent.height}};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    const CameraConstants constants{camera.view(), camera.projectionMatrix(float(image.x) / float(image.y))};
    pipeline.layout().pushConstants(cmd, &constants, sizeof constants);
    const VkBuffer vertexBuffer = scene.vertexBuffer().handle();
    const VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &vertexBuffer, &offset);
    vkCmdBindIndexBuffer(cmd, scene.indexBuffer().handle(), 0, VK_INDEX_TYPE_UINT32);
    std::optional<std::pair<const Image*, VkSampler>> bound;
    std::optional<VkCullModeFlags> cullMode;
    for (const GpuDraw& draw : scene.draws()) {
        const bool cullBack = rule == CullRule::Back || (rule == CullRule::Material && !draw.doubleSided);
        const VkCullModeFlags wanted = cullBack ? VK_CULL_MODE_BACK_BIT : VK_CULL_MODE_NONE;
        if (cullMode != wanted) {
            vkCmdSetCullMode(cmd, wanted);
            cullMode = wanted;
        }
        const Image& texture = scene.baseColorTexture(draw.material);
        const std::pair binding{&texture, scene.sampler(draw.material)};
        if (bound != binding) {
            pipeline.layout().bindDescriptors(
                cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, arena,
                {DescriptorResource::buffer("Materials", scene.materialBuffer().handle()),
                 DescriptorResource::sampledImage("baseColorTexture", texture.view(), binding.second)});
            bound = binding;
        }
        // firstInstance is the material index the shaders read as gl_InstanceIndex.
        vkCmdDrawIndexed(cmd, draw.indexCount, 1, draw.firstIndex, draw.vertexOffset, draw.material);
    }
}

}  // namespace

const NodeTypeInfo& GBufferNode::typeInfo() {
    static const NodeTypeInfo info{
        "GBuffer",
        "Rasterizes the scene from the camera into view-space normals, linear depth and albedo",
        {},
        {{"normal", SlotKind::Image, "rgba16f: unit view-space normal facing the eye; w = coverage (0 on background)"},
         {"depth", SlotKind::Image, "r32f: linear view depth (distance along -Z), 0 on background"},
         {"albedo", SlotKind::Image,
          "rgba8 sRGB (reads decode it): linear base color (factor x texture x vertex colour); a = roughness"}},
        {{"cull",
          ParamType::Enum,
          "material",
          {},
          {},
          {"material", "none", "back"},
          "Faces not drawn: material (back faces of materials not doubleSided, as glTF asks), none, or back "
          "(every back face)"}},
    };
    return info;
}

void GBufferNode::setup(NodeSetup& setup) {
    const std::array<VkFormat, 3> colorFormats{kNormalFormat, kDepthFormat, kAlbedoFormat};
    if (!pipeline_) {
        GraphicsPipelineDesc desc;
        desc.vertex = setup.compiler().compile("gbuffer.vert");
        desc.fragment = setup.compiler().compile("gbuffer.frag");
        desc.vertexBindings = {{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX}};
        desc.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, position)},
                                 {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)},
                                 {2, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv)},
                                 {3, 0, VK_FORMAT_R8G8B8A8_UNORM, offsetof(Vertex, color)}};
        desc.colorFormats = {colorFormats.begin(), colorFormats.end()};
        desc.depthFormat = kZBufferFormat;
        desc.dynamicCullMode = true;  // per draw, and `cull` changes without a rebuild
        desc.name = setup.scoped();
        desc.hostLayouts = gbufferLayouts();
        pipeline_ = std::make_unique<GraphicsPipeline>(setup.context(), desc);
    }

    const std::array<std::string, 3> colors{setup.output("normal"), setup.output("depth"), setup.output("albedo")};
    const std::string zbuffer = setup.scoped("zbuffer");
    const FrameInputs& inputs = setup.frameInputs();
    setup.graph().addPass(setup.scoped(), PassQueue::Graphics, [&](PassBuilder& b) {
        // What drawScene reads besides the node's `cull`.
        b.cacheWhileUnchanged([this, &inputs] {
            return StateHash()
                .add(paramsVersion())
                .add(inputs.camera)
                .add(inputs.window)
                .add(inputs.scene ? inputs.scene->id() : 0u)
                .value();
        });
        std::array<ImageHandle, 3> colorImages;
        for (size_t i = 0; i < colors.size(); ++i)
            colorImages[i] = b.createImage(colors[i], {ImageSize::relative(1.0f), colorFormats[i]}, ResourceUse::ColorAttachment);
        const ImageHandle zbufferImage =
            b.createImage(zbuffer, {ImageSize::relative(1.0f), kZBufferFormat}, ResourceUse::DepthAttachment);
        return [this, colorImages, zbufferImage, &inputs](PassContext& ctx) {
            const Extent extent = ctx.outputExtent();
            std::array<VkRenderingAttachmentInfo, 3> colorAttachments;
            for (size_t i = 0; i < colorImages.size(); ++i)
                colorAttachments[i] =
                    clearedAttachment(ctx.image(colorImages[i]).view(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                      VkClearValue{.color = {{0.0f, 0.0f, 0.0f, 0.0f}}});
            const VkRenderingAttachmentInfo depthAttachment =
                clearedAttachment(ctx.image(zbufferImage).view(), VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                                  VkClearValue{.depthStencil = {1.0f, 0}});
            VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
            rendering.renderArea = {{0, 0}, {extent.width, extent.height}};
            rendering.layerCount = 1;
            rendering.colorAttachmentCount = uint32_t(colorAttachments.size());
            rendering.pColorAttachments = colorAttachments.data();
            rendering.pDepthAttachment = &depthAttachment;
            vkCmdBeginRendering(ctx.cmd(), &rendering);
            // Without a scene every pixel stays background, and the outputs still exist
            // for the passes that read them.
            if (inputs.scene)
                drawScene(ctx.cmd(), ctx.descriptors(), *pipeline_, *inputs.scene, inputs.camera, inputs.window, extent,
                          static_cast<CullRule>(enumIndex("cull")));
            vkCmdEndRendering(ctx.cmd());
        };
    });
}

std::optional<TileFootprint> GBufferNode::tileFootprint(uint32_t, uint32_t) const {
    return TileFootprint{};  // every pixel rasterized on its own, through ImageWindow
}

LW_REGISTER_NODE(GBufferNode)

}  // namespace lw
