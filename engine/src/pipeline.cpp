#include "lightwarp/pipeline.hpp"

#include <algorithm>
#include <map>
#include <set>

#include "lightwarp/context.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

DescriptorResource DescriptorResource::storageImage(std::string name, VkImageView view, VkFormat format) {
    return {std::move(name), VkDescriptorImageInfo{VK_NULL_HANDLE, view, VK_IMAGE_LAYOUT_GENERAL}, format};
}

DescriptorResource DescriptorResource::sampledImage(std::string name, VkImageView view, VkSampler sampler) {
    return {std::move(name), VkDescriptorImageInfo{sampler, view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL}};
}

DescriptorResource DescriptorResource::buffer(std::string name, VkBuffer buffer, VkDeviceSize offset, VkDeviceSize range) {
    return {std::move(name), VkDescriptorBufferInfo{buffer, offset, range}};
}

DescriptorArena::DescriptorArena(const Context& context) : context_(context) {}

DescriptorArena::~DescriptorArena() {
    for (VkDescriptorPool pool : pools_) vkDestroyDescriptorPool(context_.device(), pool, nullptr);
}

VkDescriptorPool DescriptorArena::newPool() {
    constexpr uint32_t kSetsPerPool = 256;
    const VkDescriptorPoolSize sizes[] = {
        {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, kSetsPerPool * 4},  {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, kSetsPerPool * 4},
        {VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE, kSetsPerPool},      {VK_DESCRIPTOR_TYPE_SAMPLER, kSetsPerPool},
        {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, kSetsPerPool * 2}, {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kSetsPerPool * 4},
    };
    VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    info.maxSets = kSetsPerPool;
    info.poolSizeCount = static_cast<uint32_t>(std::size(sizes));
    info.pPoolSizes = sizes;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    check(vkCreateDescriptorPool(context_.device(), &info, nullptr, &pool), "vkCreateDescriptorPool");
    pools_.push_back(pool);
    return pool;
}

VkDescriptorSet DescriptorArena::allocate(VkDescriptorSetLayout layout) {
    VkDescriptorSetAllocateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    info.descriptorSetCount = 1;
    info.pSetLayouts = &layout;
    VkDescriptorSet set = VK_NULL_HANDLE;
    while (true) {
        if (current_ == pools_.size()) newPool();
        info.descriptorPool = pools_[current_];
        const VkResult result = vkAllocateDescriptorSets(context_.device(), &info, &set);
        if (result == VK_ERROR_OUT_OF_POOL_MEMORY || result == VK_ERROR_FRAGMENTED_POOL) {
            ++current_;  // this pool is full: move on to the next
            continue;
        }
        check(result, "vkAllocateDescriptorSets");
        return set;
    }
}

void DescriptorArena::reset() {
    for (VkDescriptorPool pool : pools_) vkResetDescriptorPool(context_.device(), pool, 0);
    current_ = 0;
}

PipelineLayout::PipelineLayout(const Context& context, ShaderReflection reflection, const std::string& name)
    : context_(context), reflection_(std::move(reflection)), name_(name) {
    std::map<uint32_t, std::vector<VkDescriptorSetLayoutBinding>> sets;
    for (const ShaderBinding& binding : reflection_.bindings) {
        if (binding.count == 0) throw Error(name + ": runtime-sized descriptor array '" + binding.name + "' is not supported");
        sets[binding.set].push_back({binding.binding, binding.type, binding.count, binding.stages, nullptr});
    }
    const uint32_t setCount = sets.empty() ? 0 : sets.rbegin()->first + 1;
    try {
        for (uint32_t set = 0; set < setCount; ++set) {
            const auto& bindings = sets[set];
            VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
            info.bindingCount = static_cast<uint32_t>(bindings.size());
            info.pBindings = bindings.data();
            VkDescriptorSetLayout layout = VK_NULL_HANDLE;
            check(vkCreateDescriptorSetLayout(context.device(), &info, nullptr, &layout), name + ": descriptor set layout");
            setLayouts_.push_back(layout);
        }
        VkPushConstantRange range{reflection_.pushConstantStages, 0, reflection_.pushConstantSize};
        VkPipelineLayoutCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
        info.setLayoutCount = static_cast<uint32_t>(setLayouts_.size());
        info.pSetLayouts = setLayouts_.data();
        info.pushConstantRangeCount = reflection_.pushConstantSize ? 1 : 0;
        info.pPushConstantRanges = &range;
        if (reflection_.pushConstantSize > context.properties().limits.maxPushConstantsSize)
            throw Error(name + ": push constants of " + std::to_string(reflection_.pushConstantSize) +
                        " bytes exceed the device limit");
        check(vkCreatePipelineLayout(context.device(), &info, nullptr, &layout_), name + ": pipeline layout");
        context.setName(layout_, VK_OBJECT_TYPE_PIPELINE_LAYOUT, name);
    } catch (...) {
        for (VkDescriptorSetLayout layout : setLayouts_) vkDestroyDescriptorSetLayout(context.device(), layout, nullptr);
        throw;
    }
}

PipelineLayout::~PipelineLayout() {
    vkDestroyPipelineLayout(context_.device(), layout_, nullptr);
    for (VkDescriptorSetLayout layout : setLayouts_) vkDestroyDescriptorSetLayout(context_.device(), layout, nullptr);
}

void PipelineLayout::bindDescriptors(VkCommandBuffer cmd, VkPipelineBindPoint bindPoint, DescriptorArena& arena,
                                     const std::vector<DescriptorResource>& resources) const {
    for (const DescriptorResource& resource : resources)
        if (!reflection_.find(resource.name)) throw Error(name_ + ": the shader has no resource named '" + resource.name + "'");
    std::vector<VkDescriptorSet> sets(setLayouts_.size());
    std::vector<VkWriteDescriptorSet> writes;
    writes.reserve(reflection_.bindings.size());
    for (const ShaderBinding& binding : reflection_.bindings) {
        auto resource = std::find_if(resources.begin(), resources.end(), [&](const DescriptorResource& r) {
            return r.name == binding.name || (!binding.blockName.empty() && r.name == binding.blockName);
        });
        if (resource == resources.end()) throw Error(name_ + ": no resource bound to '" + binding.name + "'");
        VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        write.dstBinding = binding.binding;
        write.descriptorCount = 1;
        write.descriptorType = binding.type;
        const bool isBuffer =
            binding.type == VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER || binding.type == VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        if (isBuffer != std::holds_alternative<VkDescriptorBufferInfo>(resource->info))
            throw Error(name_ + ": '" + binding.name + "' is a " + (isBuffer ? "buffer" : "image") + " in the shader");
        if (isBuffer)
            write.pBufferInfo = &std::get<VkDescriptorBufferInfo>(resource->info);
        else
            write.pImageInfo = &std::get<VkDescriptorImageInfo>(resource->info);
        if (binding.type == VK_DESCRIPTOR_TYPE_STORAGE_IMAGE && binding.storageFormat != VK_FORMAT_UNDEFINED &&
            resource->format != VK_FORMAT_UNDEFINED && resource->format != binding.storageFormat)
            throw Error(name_ + ": storage image '" + binding.name + "' is " + formatName(binding.storageFormat) +
                        " in the shader but the bound image is " + formatName(resource->format));
        if (binding.type == VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER && !write.pImageInfo->sampler)
            throw Error(name_ + ": '" + binding.name + "' needs a sampler (bind it with sampledImage)");
        writes.push_back(write);
    }
    for (size_t set = 0; set < sets.size(); ++set) sets[set] = arena.allocate(setLayouts_[set]);
    for (size_t i = 0; i < writes.size(); ++i) writes[i].dstSet = sets[reflection_.bindings[i].set];
    vkUpdateDescriptorSets(context_.device(), static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
    if (!sets.empty())
        vkCmdBindDescriptorSets(cmd, bindPoint, layout_, 0, static_cast<uint32_t>(sets.size()), sets.data(), 0, nullptr);
}

void PipelineLayout::pushConstants(VkCommandBuffer cmd, const void* bytes, uint32_t size) const {
    if (size != reflection_.pushConstantSize)
        throw Error(name_ + ": push constants of " + std::to_string(size) + " bytes given, the shader declares " +
                    std::to_string(reflection_.pushConstantSize));
    if (size) vkCmdPushConstants(cmd, layout_, reflection_.pushConstantStages, 0, size, bytes);
}

namespace {

VkShaderModule createModule(const Context& context, const ShaderBinary& shader) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = shader.spirv.size() * sizeof(uint32_t);
    info.pCode = shader.spirv.data();
    VkShaderModule module = VK_NULL_HANDLE;
    check(vkCreateShaderModule(context.device(), &info, nullptr, &module), "shader module " + shader.path.string());
    return module;
}

struct ScopedModule {
    const Context& context;
    VkShaderModule module;
    ~ScopedModule() { vkDestroyShaderModule(context.device(), module, nullptr); }
};

std::string pipelineName(const ShaderBinary& shader) { return shader.path.filename().string(); }

// Checks `host` against every stage that declares the block; a described block that no
// stage declares is an error too (a misspelt name would otherwise check nothing).
void checkHostLayouts(const std::vector<const ShaderBinary*>& stages, const HostBlockLayouts& host) {
    bool pushConstantsFound = false;
    std::set<std::string> buffersFound;
    std::string files;
    for (const ShaderBinary* shader : stages) {
        const std::string file = pipelineName(*shader);
        files += (files.empty() ? "" : ", ") + file;
        const ShaderReflection& reflection = shader->reflection;
        if (host.pushConstants && reflection.pushConstantSize) {
            checkHostLayout(file + ": push-constant block '" + reflection.pushConstantBlock + "'", reflection.pushConstantSize,
                            reflection.pushConstantMembers, *host.pushConstants);
            pushConstantsFound = true;
        }
        for (const auto& [name, layout] : host.buffers) {
            const ShaderBinding* binding = reflection.find(name);
            if (!binding) continue;
            if (binding->type != VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER && binding->type != VK_DESCRIPTOR_TYPE_STORAGE_BUFFER)
                throw Error(file + ": '" + name + "' is not a uniform or storage block, but " + layout.type + " describes it");
            checkHostLayout(file + ": block '" + binding->blockName + "'", binding->blockSize, binding->members, layout);
            buffersFound.insert(name);
        }
    }
    if (host.pushConstants && !pushConstantsFound)
        throw Error(files + ": no push-constant block, but " + host.pushConstants->type + " describes one");
    for (const auto& [name, layout] : host.buffers)
        if (!buffersFound.count(name))
            throw Error(files + ": no block named '" + name + "', but " + layout.type + " describes one");
}

const ShaderReflection& checkedReflection(const ShaderBinary& shader, const HostBlockLayouts& host) {
    checkHostLayouts({&shader}, host);
    return shader.reflection;
}

}  // namespace

ComputePipeline::ComputePipeline(const Context& context, const ShaderBinary& shader, const HostBlockLayouts& host)
    : context_(context), layout_(context, checkedReflection(shader, host), pipelineName(shader)) {
    if (shader.stage != VK_SHADER_STAGE_COMPUTE_BIT) throw Error(shader.path.string() + " is not a compute shader");
    ScopedModule module{context, createModule(context, shader)};
    VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    info.stage.module = module.module;
    info.stage.pName = "main";
    info.layout = layout_.handle();
    check(vkCreateComputePipelines(context.device(), VK_NULL_HANDLE, 1, &info, nullptr, &pipeline_),
          "compute pipeline " + shader.path.string());
    context.setName(pipeline_, VK_OBJECT_TYPE_PIPELINE, pipelineName(shader));
}

ComputePipeline::ComputePipeline(const Context& context, ShaderCompiler& compiler, const std::filesystem::path& shader,
                                 const ShaderDefines& defines, const HostBlockLayouts& host)
    : ComputePipeline(context, compiler.compile(shader, defines), host) {}

ComputePipeline::ComputePipeline(const Context& context, ShaderCompiler& compiler, const std::filesystem::path& shader,
                                 const HostBlockLayouts& host)
    : ComputePipeline(context, compiler, shader, {}, host) {}

ComputePipeline::~ComputePipeline() { vkDestroyPipeline(context_.device(), pipeline_, nullptr); }

void ComputePipeline::dispatchBytes(VkCommandBuffer cmd, DescriptorArena& arena, const std::vector<DescriptorResource>& resources,
                                    const void* constants, uint32_t constantsSize, uint32_t width, uint32_t height,
                                    uint32_t depth) const {
    // Descriptors first: they validate every resource before anything is recorded.
    layout_.bindDescriptors(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, arena, resources);
    layout_.pushConstants(cmd, constants, constantsSize);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
    const auto& size = reflection().localSize;
    vkCmdDispatch(cmd, (width + size[0] - 1) / size[0], (height + size[1] - 1) / size[1], (depth + size[2] - 1) / size[2]);
}

namespace {

ShaderReflection mergedReflection(const GraphicsPipelineDesc& desc) {
    checkHostLayouts({&desc.vertex, &desc.fragment}, desc.hostLayouts);
    ShaderReflection reflection = desc.vertex.reflection;
    reflection.merge(desc.fragment.reflection);
    return reflection;
}

}  // namespace

GraphicsPipeline::GraphicsPipeline(const Context& context, const GraphicsPipelineDesc& desc)
    : context_(context), layout_(context, mergedReflection(desc), desc.name) {
    ScopedModule vertex{context, createModule(context, desc.vertex)};
    ScopedModule fragment{context, createModule(context, desc.fragment)};
    VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                                 {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = vertex.module;
    stages[0].pName = "main";
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = fragment.module;
    stages[1].pName = "main";

    VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vertexInput.vertexBindingDescriptionCount = static_cast<uint32_t>(desc.vertexBindings.size());
    vertexInput.pVertexBindingDescriptions = desc.vertexBindings.data();
    vertexInput.vertexAttributeDescriptionCount = static_cast<uint32_t>(desc.vertexAttributes.size());
    vertexInput.pVertexAttributeDescriptions = desc.vertexAttributes.data();
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = desc.cullMode;
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth.depthTestEnable = desc.depthFormat != VK_FORMAT_UNDEFINED;
    depth.depthWriteEnable = depth.depthTestEnable;
    depth.depthCompareOp = VK_COMPARE_OP_LESS;
    std::vector<VkPipelineColorBlendAttachmentState> blends(desc.colorFormats.size());
    for (auto& blend : blends)
        blend.colorWriteMask =
            VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
    VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blend.attachmentCount = static_cast<uint32_t>(blends.size());
    blend.pAttachments = blends.data();
    const VkDynamicState dynamicStates[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR, VK_DYNAMIC_STATE_CULL_MODE};
    VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamic.dynamicStateCount = desc.dynamicCullMode ? 3 : 2;
    dynamic.pDynamicStates = dynamicStates;
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = static_cast<uint32_t>(desc.colorFormats.size());
    rendering.pColorAttachmentFormats = desc.colorFormats.data();
    rendering.depthAttachmentFormat = desc.depthFormat;

    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    info.pNext = &rendering;
    info.stageCount = 2;
    info.pStages = stages;
    info.pVertexInputState = &vertexInput;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewport;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = &depth;
    info.pColorBlendState = &blend;
    info.pDynamicState = &dynamic;
    info.layout = layout_.handle();
    check(vkCreateGraphicsPipelines(context.device(), VK_NULL_HANDLE, 1, &info, nullptr, &pipeline_),
          "graphics pipeline " + desc.name);
    context.setName(pipeline_, VK_OBJECT_TYPE_PIPELINE, desc.name);
}

GraphicsPipeline::~GraphicsPipeline() { vkDestroyPipeline(context_.device(), pipeline_, nullptr); }

}  // namespace lw
