// Range-checked reads of a parsed model's accessors, converted to the types of lw::Vertex.
#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "scene_gltf.hpp"

namespace lw::gltf {

namespace {

void expectType(const ModelContext& context, int index, const std::string& role, int type,
                std::initializer_list<int> componentTypes) {
    const tinygltf::Accessor& accessor = context.model.accessors[size_t(index)];
    if (accessor.type != type ||
        std::find(componentTypes.begin(), componentTypes.end(), accessor.componentType) == componentTypes.end()) {
        throw context.fail("accessor " + std::to_string(index) + " (" + role + ") has type " + std::to_string(accessor.type) +
                           " / component type " + std::to_string(accessor.componentType) + ", not the expected ones");
    }
}

}  // namespace

AccessorData accessor(const ModelContext& context, int index, const std::string& role) {
    if (index < 0 || size_t(index) >= context.model.accessors.size())
        throw context.fail(role + " accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& accessor = context.model.accessors[size_t(index)];
    const std::string where = "accessor " + std::to_string(index) + " (" + role + ")";
    if (accessor.sparse.isSparse) throw context.fail(where + " is sparse, which is not supported");
    if (accessor.bufferView < 0 || size_t(accessor.bufferView) >= context.model.bufferViews.size()) {
        throw context.fail(where + " has no bufferView");
    }
    const tinygltf::BufferView& view = context.model.bufferViews[size_t(accessor.bufferView)];
    if (view.buffer < 0 || size_t(view.buffer) >= context.model.buffers.size())
        throw context.fail(where + " uses a missing buffer");
    const std::vector<unsigned char>& data = context.model.buffers[size_t(view.buffer)].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
        throw context.fail("bufferView " + std::to_string(accessor.bufferView) + " extends past the end of its buffer");
    }
    const int componentSize = tinygltf::GetComponentSizeInBytes(uint32_t(accessor.componentType));
    const int components = tinygltf::GetNumComponentsInType(uint32_t(accessor.type));
    if (componentSize <= 0 || components <= 0) throw context.fail(where + " has an invalid component type or type");
    const size_t elementSize = size_t(componentSize) * size_t(components);
    const size_t stride = view.byteStride != 0 ? view.byteStride : elementSize;
    if (stride < elementSize) throw context.fail(where + " has a byteStride smaller than its elements");
    // offset + stride * (count - 1) + elementSize <= byteLength, without overflow.
    const size_t available = accessor.byteOffset <= view.byteLength ? view.byteLength - accessor.byteOffset : 0;
    if (accessor.byteOffset > view.byteLength ||
        (accessor.count > 0 && (available < elementSize || (accessor.count - 1) > (available - elementSize) / stride))) {
        throw context.fail(where + " with " + std::to_string(accessor.count) + " elements reads past the end of bufferView " +
                           std::to_string(accessor.bufferView));
    }
    return {data.data() + view.byteOffset + accessor.byteOffset, stride, accessor.count, accessor.componentType,
            accessor.normalized};
}

std::vector<glm::vec3> readVec3(const ModelContext& context, int index, const std::string& role) {
    const AccessorData data = accessor(context, index, role);
    expectType(context, index, role, TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT});
    std::vector<glm::vec3> values(data.count);
    for (size_t i = 0; i < data.count; ++i) {
        values[i] = {data.element<float>(i, 0), data.element<float>(i, 1), data.element<float>(i, 2)};
        if (!std::isfinite(values[i].x + values[i].y + values[i].z)) {
            throw context.fail(role + " " + std::to_string(i) + " has a non-finite (NaN or infinite) coordinate");
        }
    }
    return values;
}

std::vector<glm::vec2> readTexcoords(const ModelContext& context, int index, const std::string& role) {
    const AccessorData data = accessor(context, index, role);
    expectType(context, index, role, TINYGLTF_TYPE_VEC2,
               {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
    if (data.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !data.normalized) {
        throw context.fail("accessor " + std::to_string(index) + " (" + role +
                           ") has integer texture coordinates that are not normalized");
    }
    std::vector<glm::vec2> values(data.count);
    for (size_t i = 0; i < data.count; ++i) {
        for (int c = 0; c < 2; ++c) {
            switch (data.componentType) {
                case TINYGLTF_COMPONENT_TYPE_FLOAT: values[i][c] = data.element<float>(i, size_t(c)); break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: values[i][c] = data.element<uint8_t>(i, size_t(c)) / 255.0f; break;
                default: values[i][c] = data.element<uint16_t>(i, size_t(c)) / 65535.0f; break;
            }
        }
        if (!std::isfinite(values[i].x + values[i].y)) throw context.fail(role + " " + std::to_string(i) + " is non-finite");
    }
    return values;
}

AccessorData indexAccessor(const ModelContext& context, int index, const std::string& role) {
    const AccessorData data = accessor(context, index, role);
    expectType(
        context, index, role, TINYGLTF_TYPE_SCALAR,
        {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
    return data;
}

std::vector<uint32_t> readIndices(const ModelContext& context, const AccessorData& data, const std::string& role,
                                  size_t vertexCount) {
    std::vector<uint32_t> values(data.count);
    for (size_t i = 0; i < data.count; ++i) {
        switch (data.componentType) {
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: values[i] = data.element<uint8_t>(i, 0); break;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: values[i] = data.element<uint16_t>(i, 0); break;
            default: values[i] = data.element<uint32_t>(i, 0); break;
        }
        if (values[i] >= vertexCount) {
            throw context.fail(role + " " + std::to_string(i) + " is " + std::to_string(values[i]) + ", out of range for " +
                               std::to_string(vertexCount) + " vertices");
        }
    }
    return values;
}

}  // namespace lw::gltf
