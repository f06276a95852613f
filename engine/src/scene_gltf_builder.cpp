// The Scene of a parsed glTF model: the triangle-list primitives of every mesh node,
// flattened into world space, within the vertex and triangle limits.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <set>

#include "scene_gltf.hpp"

namespace lw::gltf {

namespace {

class SceneBuilder {
public:
    SceneBuilder(const ModelContext& context, const SceneLimits& limits) : context_(context), limits_(limits) {}

    Scene build() {
        convertMaterials(context_, scene_);
        for (const auto& [nodeIndex, transform] : meshNodes(context_, limits_.maxNodeDepth)) {
            const tinygltf::Mesh& mesh = context_.model.meshes[size_t(context_.model.nodes[nodeIndex].mesh)];
            for (const tinygltf::Primitive& primitive : mesh.primitives) {
                if (primitive.mode != TINYGLTF_MODE_TRIANGLES) {
                    ++skippedPrimitives_;
                    continue;
                }
                addPrimitive(primitive, size_t(context_.model.nodes[nodeIndex].mesh), transform);
            }
        }
        if (skippedPrimitives_ > 0)
            context_.note("skipped " + std::to_string(skippedPrimitives_) + " primitives that are not triangle lists");
        if (scene_.meshes.empty()) throw context_.fail("contains no triangle meshes");
        if (scene_.materials.empty()) scene_.materials.emplace_back();
        scene_.bounds = computeBounds(scene_.meshes);
        return std::move(scene_);
    }

private:
    std::string meshName(size_t meshIndex) const {
        const std::string& name = context_.model.meshes[meshIndex].name;
        return name.empty() ? "#" + std::to_string(meshIndex) : name;
    }

    std::vector<uint32_t> readIndices(int index, const std::string& role, size_t vertexCount) const {
        const AccessorData data = indexAccessor(context_, index, role);
        checkTriangleBudget(data.count, role);
        return gltf::readIndices(context_, data, role, vertexCount);
    }

    void checkTriangleBudget(size_t indexCount, const std::string& role) const {
        if (indexCount % 3 != 0)
            throw context_.fail(role + ": " + std::to_string(indexCount) + " indices do not form whole triangles");
        if (triangles_ + indexCount / 3 > limits_.maxTriangles) {
            throw context_.fail("more than the limit of " + std::to_string(limits_.maxTriangles) + " triangles");
        }
    }

    void addPrimitive(const tinygltf::Primitive& primitive, size_t meshIndex, const glm::mat4& transform) {
        const std::string name = "mesh '" + meshName(meshIndex) + "'";
        const auto attribute = [&](const char* key) {
            const auto found = primitive.attributes.find(key);
            return found == primitive.attributes.end() ? -1 : found->second;
        };
        const int positionAccessor = attribute("POSITION");
        if (positionAccessor < 0) throw context_.fail(name + " has a primitive without POSITION");
        // The count is checked against the limit before any vertex is allocated.
        const size_t vertexCount = accessor(context_, positionAccessor, name + " POSITION").count;
        if (vertices_ + vertexCount > limits_.maxVertices) {
            throw context_.fail("more than the limit of " + std::to_string(limits_.maxVertices) + " vertices");
        }
        Mesh mesh;
        if (primitive.indices >= 0) {
            mesh.indices = readIndices(primitive.indices, name + " index", vertexCount);
        } else {
            checkTriangleBudget(vertexCount, name + " unindexed vertices");
            mesh.indices.resize(vertexCount);
            std::iota(mesh.indices.begin(), mesh.indices.end(), 0u);
        }
        const std::vector<glm::vec3> positions = readVec3(context_, positionAccessor, name + " POSITION");
        std::vector<glm::vec3> normals;
        if (const int normalAccessor = attribute("NORMAL"); normalAccessor >= 0) {
            normals = readVec3(context_, normalAccessor, name + " NORMAL");
            if (normals.size() != vertexCount)
                throw context_.fail(name + " has a NORMAL count that differs from its POSITION count");
        }
        std::vector<glm::vec2> texcoords;
        if (const int texcoordAccessor = attribute("TEXCOORD_0"); texcoordAccessor >= 0) {
            texcoords = readTexcoords(context_, texcoordAccessor, name + " TEXCOORD_0");
            if (texcoords.size() != vertexCount)
                throw context_.fail(name + " has a TEXCOORD_0 count that differs from its POSITION count");
        }
        const bool normalsUsable = !normals.empty() && std::all_of(normals.begin(), normals.end(),
                                                                   [](const glm::vec3& n) { return glm::dot(n, n) > 1e-20f; });
        mesh.vertices.resize(vertexCount);
        for (size_t i = 0; i < vertexCount; ++i) {
            mesh.vertices[i] = {positions[i], normalsUsable ? normals[i] : glm::vec3(0.0f),
                                texcoords.empty() ? glm::vec2(0.0f) : texcoords[i]};
        }
        transformMesh(mesh, transform);
        const auto finitePosition = [](const Vertex& vertex) {
            return std::isfinite(vertex.position.x) && std::isfinite(vertex.position.y) && std::isfinite(vertex.position.z);
        };
        if (!std::all_of(mesh.vertices.begin(), mesh.vertices.end(), finitePosition))
            throw context_.fail(name + " has positions beyond the float range once transformed by its node");
        if (!normalsUsable) {
            computeSmoothNormals(mesh);
            if (notedMeshes_.insert(meshIndex).second) {
                context_.note(name + (normals.empty() ? " has no normals" : " has zero-length normals") +
                              "; computed smooth area-weighted normals");
            }
        }
        mesh.material = materialIndex(primitive.material);
        vertices_ += vertexCount;
        triangles_ += mesh.indices.size() / 3;
        scene_.meshes.push_back(std::move(mesh));
    }

    uint32_t materialIndex(int gltfMaterial) {
        if (gltfMaterial >= 0) {
            if (size_t(gltfMaterial) >= context_.model.materials.size())
                throw context_.fail("material " + std::to_string(gltfMaterial) + " does not exist");
            return uint32_t(gltfMaterial);
        }
        if (!defaultMaterial_) {
            defaultMaterial_ = uint32_t(scene_.materials.size());
            scene_.materials.emplace_back();
        }
        return *defaultMaterial_;
    }

    const ModelContext& context_;
    const SceneLimits& limits_;
    Scene scene_;
    std::optional<uint32_t> defaultMaterial_;
    std::set<size_t> notedMeshes_;
    size_t skippedPrimitives_ = 0;
    uint64_t vertices_ = 0;
    uint64_t triangles_ = 0;
};

}  // namespace

Scene buildScene(const ModelContext& context, const SceneLimits& limits) { return SceneBuilder(context, limits).build(); }

}  // namespace lw::gltf
