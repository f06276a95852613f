#pragma once
// What the files of the glTF 2.0 loader share; private to the engine. The file is untrusted:
// every reference tinygltf would follow is vetted first (URIs, buffer views, GLB chunks),
// tinygltf only reaches the file system through callbacks confined to the model's folder,
// and every accessor is range-checked before it is read.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <tiny_gltf.h>
#include <glm/glm.hpp>

#include "lightwarp/error.hpp"
#include "lightwarp/log.hpp"
#include "lightwarp/scene.hpp"

namespace lw::gltf {

// scene_gltf_validation.cpp: what is checked before tinygltf parses anything.

// SceneLimits::maxFileBytes, capped at tinygltf's 32-bit lengths.
uint64_t maxFileBytes(const SceneLimits& limits);
// The size limits, the GLB chunks, the JSON's syntax and nesting, and the references
// tinygltf follows while parsing (files, buffer views of images).
void checkBeforeParsing(std::span<const unsigned char> bytes, bool binary, const SceneLimits& limits, const std::string& label);

// scene_gltf_sandbox.cpp: tinygltf's parse, confined to the model's folder and the limits.

// The whole file, refused when it is not a regular file or exceeds maxBytes.
std::vector<unsigned char> readBoundedFile(const std::filesystem::path& path, uint64_t maxBytes, const std::string& label);
// Of bytes that passed checkBeforeParsing; relative URIs resolve in modelFolder.
tinygltf::Model parseInSandbox(std::span<const unsigned char> bytes, bool binary, const std::filesystem::path& modelFolder,
                               const SceneLimits& limits, const std::string& label);

// A parsed model with where its conversion reports: errors and notes name `label`, notes go to `log`.
struct ModelContext {
    const tinygltf::Model& model;
    const std::string& label;
    const LogCallback& log;

    Error fail(const std::string& what) const { return Error(label + ": " + what); }
    void note(std::string what) const {
        if (log) log({LogLevel::Note, label, std::move(what)});
    }
};

// scene_gltf_accessors.cpp: range-checked reads of accessors; `role` says what the
// accessor is for in errors.

// A range-checked view of an accessor's elements.
struct AccessorData {
    const unsigned char* first;
    size_t stride;
    size_t count;
    int componentType;
    bool normalized;

    template <typename T>
    T element(size_t index, size_t component) const {
        T value;
        std::memcpy(&value, first + index * stride + component * sizeof(T), sizeof(T));
        return value;
    }
};

AccessorData accessor(const ModelContext& context, int index, const std::string& role);
std::vector<glm::vec3> readVec3(const ModelContext& context, int index, const std::string& role);
std::vector<glm::vec2> readTexcoords(const ModelContext& context, int index, const std::string& role);
// Indices are read in two steps so that their count can be checked before they are allocated.
AccessorData indexAccessor(const ModelContext& context, int index, const std::string& role);
std::vector<uint32_t> readIndices(const ModelContext& context, const AccessorData& data, const std::string& role,
                                  size_t vertexCount);

// scene_gltf_nodes.cpp: the nodes that carry a mesh, with their world transforms, depth
// first from the roots of the default scene (or every root node when there is no scene).
struct MeshNode {
    size_t node;
    glm::mat4 world;
};
std::vector<MeshNode> meshNodes(const ModelContext& context, uint32_t maxNodeDepth);

// scene_gltf_materials.cpp: the model's materials, in order, and the textures they sample.
void convertMaterials(const ModelContext& context, Scene& scene);

// scene_gltf_builder.cpp: the Scene of a parsed model.
Scene buildScene(const ModelContext& context, const SceneLimits& limits);

}  // namespace lw::gltf
