#pragma once
// Pipelines built from shaders, their layouts derived from reflection, and descriptor
// binding by the names the shader declares: a pass author never writes a layout.
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include <vulkan/vulkan.h>

#include "lightwarp/host_layout.hpp"
#include "lightwarp/shader.hpp"

namespace lw {

class Context;

// One resource bound to a shader variable by name.
struct DescriptorResource {
    std::string name;
    std::variant<VkDescriptorImageInfo, VkDescriptorBufferInfo> info;
    // Format of a bound storage image, checked against the shader's format qualifier.
    VkFormat format = VK_FORMAT_UNDEFINED;

    static DescriptorResource storageImage(std::string name, VkImageView view, VkFormat format = VK_FORMAT_UNDEFINED);
    static DescriptorResource sampledImage(std::string name, VkImageView view, VkSampler sampler);
    static DescriptorResource buffer(std::string name, VkBuffer buffer, VkDeviceSize offset = 0,
                                     VkDeviceSize range = VK_WHOLE_SIZE);
};

// Descriptor sets that live for one frame: allocated from pools that are reset together.
class DescriptorArena {
public:
    explicit DescriptorArena(const Context& context);
    ~DescriptorArena();
    DescriptorArena(const DescriptorArena&) = delete;
    DescriptorArena& operator=(const DescriptorArena&) = delete;

    VkDescriptorSet allocate(VkDescriptorSetLayout layout);
    // Every set allocated since the last reset becomes invalid.
    void reset();

private:
    VkDescriptorPool newPool();
    const Context& context_;
    std::vector<VkDescriptorPool> pools_;
    size_t current_ = 0;
};

// Layouts and pipeline layout shared by compute and graphics pipelines.
class PipelineLayout {
public:
    PipelineLayout(const Context& context, ShaderReflection reflection, const std::string& name);
    ~PipelineLayout();
    PipelineLayout(const PipelineLayout&) = delete;
    PipelineLayout& operator=(const PipelineLayout&) = delete;

    VkPipelineLayout handle() const { return layout_; }
    const ShaderReflection& reflection() const { return reflection_; }
    const std::string& name() const { return name_; }

    // Writes every binding the shader declares; throws naming the pipeline and the
    // variable for a missing, unknown or mistyped resource.
    void bindDescriptors(VkCommandBuffer cmd, VkPipelineBindPoint bindPoint, DescriptorArena& arena,
                         const std::vector<DescriptorResource>& resources) const;
    // `bytes` must match the shader's push-constant block size exactly.
    void pushConstants(VkCommandBuffer cmd, const void* bytes, uint32_t size) const;

private:
    const Context& context_;
    ShaderReflection reflection_;
    std::string name_;
    std::vector<VkDescriptorSetLayout> setLayouts_;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
};

class ComputePipeline {
public:
    // `host` describes the structs the pass pushes and the buffer blocks it fills; each is
    // checked against the shader's reflection first (checkHostLayout): a mismatch throws.
    ComputePipeline(const Context& context, const ShaderBinary& shader, const HostBlockLayouts& host = {});
    ComputePipeline(const Context& context, ShaderCompiler& compiler, const std::filesystem::path& shader,
                    const ShaderDefines& defines = {}, const HostBlockLayouts& host = {});
    ComputePipeline(const Context& context, ShaderCompiler& compiler, const std::filesystem::path& shader,
                    const HostBlockLayouts& host);
    ~ComputePipeline();
    ComputePipeline(const ComputePipeline&) = delete;
    ComputePipeline& operator=(const ComputePipeline&) = delete;

    VkPipeline handle() const { return pipeline_; }
    const PipelineLayout& layout() const { return layout_; }
    const ShaderReflection& reflection() const { return layout_.reflection(); }

    // Binds the pipeline and its resources, pushes constants, and dispatches enough
    // workgroups to cover width x height x depth invocations. A shader without push
    // constants goes through dispatchBytes(..., nullptr, 0, ...).
    template <class PushConstants>
    void dispatch(VkCommandBuffer cmd, DescriptorArena& arena, const std::vector<DescriptorResource>& resources,
                  const PushConstants& constants, uint32_t width, uint32_t height, uint32_t depth = 1) const {
        dispatchBytes(cmd, arena, resources, &constants, sizeof constants, width, height, depth);
    }
    void dispatchBytes(VkCommandBuffer cmd, DescriptorArena& arena, const std::vector<DescriptorResource>& resources,
                       const void* constants, uint32_t constantsSize, uint32_t width, uint32_t height, uint32_t depth) const;

private:
    const Context& context_;
    PipelineLayout layout_;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
};

struct GraphicsPipelineDesc {
    ShaderBinary vertex;
    ShaderBinary fragment;
    std::vector<VkVertexInputBindingDescription> vertexBindings;
    std::vector<VkVertexInputAttributeDescription> vertexAttributes;
    std::vector<VkFormat> colorFormats;
    VkFormat depthFormat = VK_FORMAT_UNDEFINED;
    VkCullModeFlags cullMode = VK_CULL_MODE_NONE;
    // When set, cullMode is ignored and the pass sets it per draw with vkCmdSetCullMode
    // (core 1.3 dynamic state) before drawing.
    bool dynamicCullMode = false;
    std::string name;
    // Checked against each stage that declares the block (see ComputePipeline).
    HostBlockLayouts hostLayouts;
};

// Raster pipeline for dynamic rendering (no render pass objects).
class GraphicsPipeline {
public:
    GraphicsPipeline(const Context& context, const GraphicsPipelineDesc& desc);
    ~GraphicsPipeline();
    GraphicsPipeline(const GraphicsPipeline&) = delete;
    GraphicsPipeline& operator=(const GraphicsPipeline&) = delete;

    VkPipeline handle() const { return pipeline_; }
    const PipelineLayout& layout() const { return layout_; }

private:
    const Context& context_;
    PipelineLayout layout_;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace lw
