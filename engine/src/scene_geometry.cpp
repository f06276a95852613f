// Operations on meshes already in world space: smooth and crease normals, affine transforms, bounds.
#include "lightwarp/scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <span>
#include <utility>

namespace lw {

size_t Scene::triangleCount() const {
    size_t count = 0;
    for (const Mesh& mesh : meshes) count += mesh.indices.size() / 3;
    return count;
}

namespace {

// Vertices at bitwise-equal positions, numbered in the order of their positions' bits:
// sorting the bits rather than hashing them keeps scans of millions of vertices fast.
struct PositionGroups {
    std::vector<uint32_t> groupOfVertex;
    size_t count = 0;
};

PositionGroups groupByPosition(const Mesh& mesh) {
    const size_t n = mesh.vertices.size();
    std::vector<std::array<uint32_t, 3>> bits(n);
    for (size_t i = 0; i < n; ++i) {
        // Adding +0 turns -0 into +0, so both spellings of a coordinate weld together.
        const glm::vec3 key = mesh.vertices[i].position + glm::vec3(0.0f);
        std::memcpy(bits[i].data(), &key, sizeof bits[i]);
    }
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return bits[a] < bits[b]; });
    PositionGroups groups{std::vector<uint32_t>(n)};
    for (size_t k = 0; k < n; ++k) {
        if (k > 0 && bits[order[k]] != bits[order[k - 1]]) ++groups.count;
        groups.groupOfVertex[order[k]] = uint32_t(groups.count);
    }
    if (n > 0) ++groups.count;
    return groups;
}

}  // namespace

void computeSmoothNormals(Mesh& mesh) {
    const PositionGroups groups = groupByPosition(mesh);
    const std::vector<uint32_t>& group = groups.groupOfVertex;
    // Unnormalized face normals are twice the triangle area: summing them weights by area.
    std::vector<glm::dvec3> sums(groups.count, glm::dvec3(0.0));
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

void computeCreaseNormals(Mesh& mesh, float creaseAngleDegrees) {
    const PositionGroups groups = groupByPosition(mesh);
    const size_t cornerCount = mesh.indices.size() - mesh.indices.size() % 3;
    // Unit face normals, and each corner's angle as its weight (zero for degenerate triangles).
    std::vector<glm::vec3> faceNormals(cornerCount / 3);
    std::vector<float> cornerAngles(cornerCount);
    for (size_t t = 0; t < faceNormals.size(); ++t) {
        const glm::dvec3 p[3] = {glm::dvec3(mesh.vertices[mesh.indices[3 * t]].position),
                                 glm::dvec3(mesh.vertices[mesh.indices[3 * t + 1]].position),
                                 glm::dvec3(mesh.vertices[mesh.indices[3 * t + 2]].position)};
        const glm::dvec3 cross = glm::cross(p[1] - p[0], p[2] - p[0]);
        const double length = glm::length(cross);
        if (!(length > 0.0) || !std::isfinite(length)) continue;
        faceNormals[t] = glm::vec3(cross / length);
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
            cornerAngles[3 * t + k] = float(std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)));
        }
    }
    // The corners around each position, grouped (counting sort).
    std::vector<size_t> firstCorner(groups.count + 1, 0);
    for (size_t c = 0; c < cornerCount; ++c) ++firstCorner[groups.groupOfVertex[mesh.indices[c]] + 1];
    for (size_t g = 0; g < groups.count; ++g) firstCorner[g + 1] += firstCorner[g];
    std::vector<uint32_t> corners(cornerCount);
    {
        std::vector<size_t> next(firstCorner.begin(), firstCorner.end() - 1);
        for (size_t c = 0; c < cornerCount; ++c) corners[next[groups.groupOfVertex[mesh.indices[c]]]++] = uint32_t(c);
    }
    // Around a position, the faces cluster by normal: a face joins the first cluster whose
    // first face is within the crease angle. Clusters are capped so that a hostile fan of
    // many different normals costs linear time; beyond the cap a face joins the nearest.
    constexpr size_t kMaxClusters = 16;
    const float cosCrease = std::cos(glm::radians(creaseAngleDegrees));
    std::vector<uint8_t> clusterOfCorner(cornerCount, 0);
    // Split vertices are appended in place; a vertex's own slot only changes its normal.
    std::vector<Vertex>& vertices = mesh.vertices;
    const size_t originalVertices = vertices.size();
    std::vector<uint8_t> clusterOfVertex(originalVertices, UINT8_MAX);  // the one a vertex kept
    struct SplitCorner {
        uint32_t vertex;
        uint8_t cluster;
        uint32_t corner;
    };
    std::vector<SplitCorner> split;  // the corners of one position, sorted by vertex and cluster
    for (size_t g = 0; g < groups.count; ++g) {
        const std::span<uint32_t> around(corners.data() + firstCorner[g], firstCorner[g + 1] - firstCorner[g]);
        std::array<glm::vec3, kMaxClusters> seeds;
        std::array<glm::dvec3, kMaxClusters> sums;
        size_t clusters = 0;
        for (const uint32_t c : around) {
            const glm::vec3 normal = faceNormals[c / 3];
            size_t chosen = 0;
            if (cornerAngles[c] > 0.0f) {
                float nearest = -2.0f;
                for (size_t k = 0; k < clusters; ++k) {
                    const float cosine = glm::dot(seeds[k], normal);
                    if (cosine >= cosCrease) {
                        chosen = k;
                        nearest = 2.0f;
                        break;
                    }
                    if (cosine > nearest) nearest = cosine, chosen = k;
                }
                if (nearest < cosCrease && clusters < kMaxClusters) {
                    chosen = clusters++;
                    seeds[chosen] = normal;
                    sums[chosen] = glm::dvec3(0.0);
                }
                sums[chosen] += double(cornerAngles[c]) * glm::dvec3(normal);
            }
            clusterOfCorner[c] = uint8_t(chosen);
        }
        const auto clusterNormal = [&](size_t k) {
            const double length = k < clusters ? glm::length(sums[k]) : 0.0;
            return length > 0.0 ? glm::vec3(sums[k] / length) : glm::vec3(0, 0, 1);
        };
        // A vertex keeps its index for the first cluster it is in; further ones are copies.
        split.clear();
        for (const uint32_t c : around) split.push_back({mesh.indices[c], clusterOfCorner[c], c});
        std::sort(split.begin(), split.end(), [](const SplitCorner& a, const SplitCorner& b) {
            return std::pair(a.vertex, a.cluster) < std::pair(b.vertex, b.cluster);
        });
        uint32_t current = 0;
        for (size_t i = 0; i < split.size(); ++i) {
            const auto [vertex, cluster, c] = split[i];
            if (i == 0 || split[i - 1].vertex != vertex || split[i - 1].cluster != cluster) {
                if (clusterOfVertex[vertex] == UINT8_MAX) {
                    clusterOfVertex[vertex] = cluster;
                    current = vertex;
                } else {
                    current = uint32_t(vertices.size());
                    const Vertex copy = vertices[vertex];
                    vertices.push_back(copy);
                }
                vertices[current].normal = clusterNormal(cluster);
            }
            mesh.indices[c] = current;
        }
    }
    for (size_t v = 0; v < originalVertices; ++v)
        if (clusterOfVertex[v] == UINT8_MAX) vertices[v].normal = glm::vec3(0, 0, 1);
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
