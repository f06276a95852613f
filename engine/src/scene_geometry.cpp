// Operations on meshes already in world space: smooth normals, affine transforms, bounds.
#include "lightwarp/scene.hpp"

#include <array>
#include <cstring>
#include <limits>
#include <unordered_map>
#include <utility>

namespace lw {

size_t Scene::triangleCount() const {
    size_t count = 0;
    for (const Mesh& mesh : meshes) count += mesh.indices.size() / 3;
    return count;
}

void computeSmoothNormals(Mesh& mesh) {
    struct PositionHash {
        size_t operator()(const glm::vec3& p) const {
            std::array<uint32_t, 3> bits;
            std::memcpy(bits.data(), &p, sizeof bits);
            return (size_t(bits[0]) * 73856093u) ^ (size_t(bits[1]) * 19349663u) ^ (size_t(bits[2]) * 83492791u);
        }
    };
    std::unordered_map<glm::vec3, uint32_t, PositionHash> groupOfPosition;
    std::vector<uint32_t> group(mesh.vertices.size());
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
        // Adding +0 turns -0 into +0, so both spellings of a coordinate weld together.
        const glm::vec3 key = mesh.vertices[i].position + glm::vec3(0.0f);
        group[i] = groupOfPosition.try_emplace(key, uint32_t(groupOfPosition.size())).first->second;
    }
    // Unnormalized face normals are twice the triangle area: summing them weights by area.
    std::vector<glm::dvec3> sums(groupOfPosition.size(), glm::dvec3(0.0));
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
        const glm::dvec3 pa(mesh.vertices[a].position), pb(mesh.vertices[b].position), pc(mesh.vertices[c].position);
        const glm::dvec3 faceNormal = glm::cross(pb - pa, pc - pa);
        sums[group[a]] += faceNormal;
        sums[group[b]] += faceNormal;
        sums[group[c]] += faceNormal;
    }
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
        const glm::dvec3 sum = sums[group[i]];
        const double length = glm::length(sum);
        // Vertices touching only degenerate triangles still need a unit normal.
        mesh.vertices[i].normal = length > 0.0 ? glm::vec3(sum / length) : glm::vec3(0, 0, 1);
    }
}

void transformMesh(Mesh& mesh, const glm::mat4& transform) {
    const glm::dmat3 linear(transform);
    // The cofactor matrix is det * inverse-transpose: the same directions without a
    // division that a nearly singular transform would blow up.
    const glm::dmat3 cofactor(glm::cross(linear[1], linear[2]), glm::cross(linear[2], linear[0]),
                              glm::cross(linear[0], linear[1]));
    const double determinant = glm::dot(linear[0], cofactor[0]);
    const glm::dmat3 normalMatrix = determinant < 0.0 ? -cofactor : cofactor;
    for (Vertex& vertex : mesh.vertices) {
        vertex.position = glm::vec3(transform * glm::vec4(vertex.position, 1.0f));
        const glm::dvec3 normal = normalMatrix * glm::dvec3(vertex.normal);
        const double length = glm::length(normal);
        if (length > 0.0) vertex.normal = glm::vec3(normal / length);
    }
    // A mirroring transform turns counter-clockwise triangles clockwise.
    if (determinant < 0.0) {
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);
    }
}

void turnZUpToYUp(Scene& scene) {
    const glm::mat4 rotation(glm::vec4(1, 0, 0, 0), glm::vec4(0, 0, -1, 0), glm::vec4(0, 1, 0, 0), glm::vec4(0, 0, 0, 1));
    for (Mesh& mesh : scene.meshes) transformMesh(mesh, rotation);
    scene.bounds = computeBounds(scene.meshes);
}

Bounds computeBounds(const std::vector<Mesh>& meshes) {
    Bounds bounds{glm::vec3(std::numeric_limits<float>::max()), glm::vec3(std::numeric_limits<float>::lowest())};
    bool any = false;
    for (const Mesh& mesh : meshes) {
        for (const Vertex& vertex : mesh.vertices) {
            bounds.min = glm::min(bounds.min, vertex.position);
            bounds.max = glm::max(bounds.max, vertex.position);
            any = true;
        }
    }
    return any ? bounds : Bounds{};
}

}  // namespace lw
