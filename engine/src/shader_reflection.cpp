// Reflection straight from SPIR-V: works the same for freshly compiled and cached
// binaries, and needs nothing from glslang's internals.
#include <algorithm>
#include <cstring>
#include <unordered_map>

#include "lightwarp/error.hpp"
#include "lightwarp/shader.hpp"

namespace lw {
namespace {

// SPIR-V opcodes, decorations and enums the reflection reads (SPIR-V spec, section 3).
enum Op : uint32_t {
    OpName = 5,
    OpMemberName = 6,
    OpExecutionMode = 16,
    OpTypeInt = 21,
    OpTypeFloat = 22,
    OpTypeVector = 23,
    OpTypeMatrix = 24,
    OpTypeImage = 25,
    OpTypeSampler = 26,
    OpTypeSampledImage = 27,
    OpTypeArray = 28,
    OpTypeRuntimeArray = 29,
    OpTypeStruct = 30,
    OpTypePointer = 32,
    OpConstant = 43,
    OpVariable = 59,
    OpDecorate = 71,
    OpMemberDecorate = 72,
};
enum Decoration : uint32_t {
    DecorationBlock = 2,
    DecorationBufferBlock = 3,
    DecorationArrayStride = 6,
    DecorationMatrixStride = 7,
    DecorationBinding = 33,
    DecorationDescriptorSet = 34,
    DecorationOffset = 35,
};
enum StorageClass : uint32_t {
    StorageUniformConstant = 0,
    StorageUniform = 2,
    StoragePushConstant = 9,
    StorageStorageBuffer = 12,
};
constexpr uint32_t kExecutionModeLocalSize = 17;
constexpr uint32_t kDimBuffer = 5;

VkFormat vkFormatOf(uint32_t spirvImageFormat) {
    switch (spirvImageFormat) {
        case 1: return VK_FORMAT_R32G32B32A32_SFLOAT;
        case 2: return VK_FORMAT_R16G16B16A16_SFLOAT;
        case 3: return VK_FORMAT_R32_SFLOAT;
        case 4: return VK_FORMAT_R8G8B8A8_UNORM;
        case 6: return VK_FORMAT_R32G32_SFLOAT;
        case 7: return VK_FORMAT_R16G16_SFLOAT;
        case 9: return VK_FORMAT_R16_SFLOAT;
        case 13: return VK_FORMAT_R8G8_UNORM;
        case 15: return VK_FORMAT_R8_UNORM;
        case 33: return VK_FORMAT_R32_UINT;
        default: return VK_FORMAT_UNDEFINED;
    }
}

struct Instruction {
    uint32_t opcode;
    const uint32_t* operands;
    uint32_t operandCount;
};

std::string literalString(const uint32_t* words, uint32_t count) {
    const char* text = reinterpret_cast<const char*>(words);
    return std::string(text, strnlen(text, count * 4));
}

struct Module {
    std::unordered_map<uint32_t, std::string> names;
    std::unordered_map<uint32_t, std::unordered_map<uint32_t, std::string>> memberNames;  // struct id -> member -> name
    std::unordered_map<uint32_t, std::unordered_map<uint32_t, uint32_t>> decorations;     // id -> decoration -> value
    std::unordered_map<uint32_t, std::unordered_map<uint32_t, std::unordered_map<uint32_t, uint32_t>>> memberDecorations;
    std::unordered_map<uint32_t, Instruction> types;  // result id -> defining instruction
    std::unordered_map<uint32_t, uint32_t> constants;
    struct Variable {
        uint32_t pointerType, id, storageClass;
    };
    std::vector<Variable> variables;
    std::array<uint32_t, 3> localSize{1, 1, 1};

    bool has(uint32_t id, uint32_t decoration) const {
        auto it = decorations.find(id);
        return it != decorations.end() && it->second.count(decoration);
    }
    uint32_t decoration(uint32_t id, uint32_t decoration) const {
        auto it = decorations.find(id);
        if (it == decorations.end() || !it->second.count(decoration)) return 0;
        return it->second.at(decoration);
    }
    uint32_t memberDecoration(uint32_t structId, uint32_t member, uint32_t decoration) const {
        auto it = memberDecorations.find(structId);
        if (it == memberDecorations.end()) return 0;
        auto m = it->second.find(member);
        if (m == it->second.end() || !m->second.count(decoration)) return 0;
        return m->second.at(decoration);
    }
    const Instruction& type(uint32_t id) const {
        auto it = types.find(id);
        if (it == types.end()) throw Error("SPIR-V reflection: unknown type id " + std::to_string(id));
        return it->second;
    }

    // Byte size of a type inside a block laid out with explicit offsets and strides.
    uint32_t sizeOf(uint32_t typeId, uint32_t matrixStride = 0) const {
        const Instruction& t = type(typeId);
        switch (t.opcode) {
            case OpTypeInt:
            case OpTypeFloat: return t.operands[1] / 8;
            case OpTypeVector: return t.operands[2] * sizeOf(t.operands[1]);
            case OpTypeMatrix: return t.operands[2] * (matrixStride ? matrixStride : sizeOf(t.operands[1]));
            case OpTypeArray: {
                const uint32_t stride = decoration(t.operands[0], DecorationArrayStride);
                return constants.at(t.operands[2]) * (stride ? stride : sizeOf(t.operands[1]));
            }
            case OpTypeStruct: {
                uint32_t size = 0;
                const uint32_t id = t.operands[0];
                for (uint32_t member = 0; member + 1 < t.operandCount; ++member)
                    size =
                        std::max(size, memberDecoration(id, member, DecorationOffset) +
                                           sizeOf(t.operands[1 + member], memberDecoration(id, member, DecorationMatrixStride)));
                return size;
            }
            default: return 0;
        }
    }

    // Appends the members of struct `structId`, at `base` bytes into the block, to `out`;
    // nested structs (and the elements of arrays of structs) follow their member, flattened.
    void flattenMembers(uint32_t structId, const std::string& prefix, uint32_t base, std::vector<BlockMember>& out) const {
        const Instruction& t = type(structId);
        const auto named = memberNames.find(structId);
        for (uint32_t member = 0; member + 1 < t.operandCount; ++member) {
            const uint32_t memberType = t.operands[1 + member];
            std::string name = "#" + std::to_string(member);  // stripped SPIR-V has no member names
            if (named != memberNames.end() && named->second.count(member)) name = named->second.at(member);
            BlockMember entry{prefix + name, base + memberDecoration(structId, member, DecorationOffset),
                              sizeOf(memberType, memberDecoration(structId, member, DecorationMatrixStride))};
            const Instruction& memberInstruction = type(memberType);
            entry.isStruct = memberInstruction.opcode == OpTypeStruct;
            uint32_t elementType = 0;
            if (memberInstruction.opcode == OpTypeArray || memberInstruction.opcode == OpTypeRuntimeArray) {
                entry.arrayStride = decoration(memberType, DecorationArrayStride);
                elementType = memberInstruction.operands[1];
            }
            out.push_back(entry);
            if (memberInstruction.opcode == OpTypeStruct)
                flattenMembers(memberType, entry.name + ".", entry.offset, out);
            else if (elementType && type(elementType).opcode == OpTypeStruct)
                flattenMembers(elementType, entry.name + "[].", entry.offset, out);
        }
    }
};

Module parse(const std::vector<uint32_t>& spirv) {
    if (spirv.size() < 5 || spirv[0] != 0x07230203u) throw Error("SPIR-V reflection: not a SPIR-V module");
    Module module;
    for (size_t at = 5; at < spirv.size();) {
        const uint32_t wordCount = spirv[at] >> 16;
        if (wordCount == 0 || at + wordCount > spirv.size()) throw Error("SPIR-V reflection: truncated instruction");
        const Instruction ins{spirv[at] & 0xffffu, &spirv[at + 1], wordCount - 1};
        switch (ins.opcode) {
            case OpName: module.names[ins.operands[0]] = literalString(ins.operands + 1, ins.operandCount - 1); break;
            case OpMemberName:
                if (ins.operandCount > 2)
                    module.memberNames[ins.operands[0]][ins.operands[1]] = literalString(ins.operands + 2, ins.operandCount - 2);
                break;
            case OpExecutionMode:
                if (ins.operands[1] == kExecutionModeLocalSize && ins.operandCount >= 5)
                    module.localSize = {ins.operands[2], ins.operands[3], ins.operands[4]};
                break;
            case OpDecorate:
                module.decorations[ins.operands[0]][ins.operands[1]] = ins.operandCount > 2 ? ins.operands[2] : 1;
                break;
            case OpMemberDecorate:
                if (ins.operandCount > 3)
                    module.memberDecorations[ins.operands[0]][ins.operands[1]][ins.operands[2]] = ins.operands[3];
                break;
            case OpTypeInt:
            case OpTypeFloat:
            case OpTypeVector:
            case OpTypeMatrix:
            case OpTypeImage:
            case OpTypeSampler:
            case OpTypeSampledImage:
            case OpTypeArray:
            case OpTypeRuntimeArray:
            case OpTypeStruct:
            case OpTypePointer: module.types[ins.operands[0]] = ins; break;
            case OpConstant:
                if (ins.operandCount >= 3) module.constants[ins.operands[1]] = ins.operands[2];
                break;
            case OpVariable: module.variables.push_back({ins.operands[0], ins.operands[1], ins.operands[2]}); break;
            default: break;
        }
        at += wordCount;
    }
    return module;
}

}  // namespace

const ShaderBinding* ShaderReflection::find(const std::string& name) const {
    for (const ShaderBinding& binding : bindings)
        if (binding.name == name || (!binding.blockName.empty() && binding.blockName == name)) return &binding;
    return nullptr;
}

void ShaderReflection::merge(const ShaderReflection& other) {
    for (const ShaderBinding& incoming : other.bindings) {
        auto same = std::find_if(bindings.begin(), bindings.end(),
                                 [&](const ShaderBinding& b) { return b.set == incoming.set && b.binding == incoming.binding; });
        if (same == bindings.end()) {
            bindings.push_back(incoming);
        } else {
            if (same->type != incoming.type)
                throw Error("binding (set " + std::to_string(incoming.set) + ", binding " + std::to_string(incoming.binding) +
                            ") has different types in two stages ('" + same->name + "', '" + incoming.name + "')");
            same->stages |= incoming.stages;
        }
    }
    std::sort(bindings.begin(), bindings.end(), [](const ShaderBinding& a, const ShaderBinding& b) {
        return std::tie(a.set, a.binding) < std::tie(b.set, b.binding);
    });
    if (pushConstantMembers.empty()) {
        pushConstantBlock = other.pushConstantBlock;
        pushConstantMembers = other.pushConstantMembers;
    }
    pushConstantSize = std::max(pushConstantSize, other.pushConstantSize);
    pushConstantStages |= other.pushConstantStages;
}

ShaderReflection reflectSpirv(const std::vector<uint32_t>& spirv, VkShaderStageFlagBits stage) {
    const Module module = parse(spirv);
    ShaderReflection reflection;
    reflection.localSize = module.localSize;
    for (const Module::Variable& variable : module.variables) {
        const Instruction& pointer = module.type(variable.pointerType);
        uint32_t typeId = pointer.operands[2];
        if (variable.storageClass == StoragePushConstant) {
            reflection.pushConstantSize = module.sizeOf(typeId);
            reflection.pushConstantStages = stage;
            reflection.pushConstantBlock = module.names.count(typeId) ? module.names.at(typeId) : "";
            module.flattenMembers(typeId, "", 0, reflection.pushConstantMembers);
            continue;
        }
        if (variable.storageClass != StorageUniformConstant && variable.storageClass != StorageUniform &&
            variable.storageClass != StorageStorageBuffer)
            continue;
        if (!module.has(variable.id, DecorationBinding)) continue;

        ShaderBinding binding;
        binding.set = module.decoration(variable.id, DecorationDescriptorSet);
        binding.binding = module.decoration(variable.id, DecorationBinding);
        binding.stages = stage;
        const Instruction* type = &module.type(typeId);
        if (type->opcode == OpTypeArray || type->opcode == OpTypeRuntimeArray) {
            binding.count = type->opcode == OpTypeArray ? module.constants.at(type->operands[2]) : 0;
            typeId = type->operands[1];
            type = &module.type(typeId);
        }
        switch (type->opcode) {
            case OpTypeImage: {
                const bool storage = type->operands[6] == 2;
                const bool texelBuffer = type->operands[2] == kDimBuffer;
                binding.type = texelBuffer
                                   ? (storage ? VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER : VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER)
                                   : (storage ? VK_DESCRIPTOR_TYPE_STORAGE_IMAGE : VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE);
                if (storage) binding.storageFormat = vkFormatOf(type->operands[7]);
                break;
            }
            case OpTypeSampledImage: binding.type = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER; break;
            case OpTypeSampler: binding.type = VK_DESCRIPTOR_TYPE_SAMPLER; break;
            case OpTypeStruct:
                binding.blockName = module.names.count(typeId) ? module.names.at(typeId) : "";
                binding.blockSize = module.sizeOf(typeId);
                module.flattenMembers(typeId, "", 0, binding.members);
                binding.type = (variable.storageClass == StorageStorageBuffer || module.has(typeId, DecorationBufferBlock))
                                   ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER
                                   : VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
                break;
            default: continue;
        }
        binding.name = module.names.count(variable.id) ? module.names.at(variable.id) : "";
        if (binding.name.empty()) binding.name = binding.blockName;
        reflection.bindings.push_back(binding);
    }
    std::sort(reflection.bindings.begin(), reflection.bindings.end(), [](const ShaderBinding& a, const ShaderBinding& b) {
        return std::tie(a.set, a.binding) < std::tie(b.set, b.binding);
    });
    return reflection;
}

}  // namespace lw
