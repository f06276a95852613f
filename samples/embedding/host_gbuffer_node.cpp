#include "host_gbuffer_node.hpp"

#include "lightwarp/error.hpp"

#include "lightwarp/render_graph.hpp"

namespace host {

const lw::NodeTypeInfo& ImportedGBufferNode::typeInfo() {
    static const lw::NodeTypeInfo info{
        "ImportedGBuffer",
        "The host application's G-buffer, imported into the graph",
        {},
        {{"normal", lw::SlotKind::Image, "rgba16f view-space normal, w = coverage"},
         {"depth", lw::SlotKind::Image, "r32f linear view depth"},
         {"albedo", lw::SlotKind::Image, "rgba8 sRGB (read decoded) linear albedo, a = roughness"}},
        {},
    };
    return info;
}

void ImportedGBufferNode::setup(lw::NodeSetup& setup) {
    // The host hands them over as written color attachments and wants them back as color
    // attachments: the graph's barriers take them to what its passes need and back.
    const lw::ExternalState attachment{VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                                       VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    const std::array<const char*, 3> slots{"normal", "depth", "albedo"};
    for (size_t i = 0; i < slots.size(); ++i) {
        if (!images_[i]) throw lw::Error(label() + ": setImages() was not called");
        setup.graph().importImage(setup.output(slots[i]), *images_[i], attachment, attachment);
    }
}

LW_REGISTER_NODE(ImportedGBufferNode)

}  // namespace host
