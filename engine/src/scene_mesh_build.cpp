// The Scene of a mesh read from a PLY, OBJ or STL file: normals where the file has none,
// vertex colours in the vertices, the material a glTF mesh without one gets.
#include <algorithm>
#include <cmath>

#include "scene_mesh_files.hpp"

namespace lw::meshfile {

void Context::checkVertices(uint64_t count) const {
    // Indices are 32-bit whatever the limit says.
    const uint64_t limit = std::min<uint64_t>(limits.maxVertices, UINT32_MAX - 1);
    if (count > limit) throw fail("more than the limit of " + std::to_string(limit) + " vertices");
}

void Context::checkTriangles(uint64_t count) const {
    if (count > limits.maxTriangles) throw fail("more than the limit of " + std::to_string(limits.maxTriangles) + " triangles");
}

namespace {

uint8_t colorByte(float c) { return uint8_t(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)); }

// In double, as glTF normals are renormalized (transformMesh): the same file in either
// format gives the same normals.
glm::vec3 unit(const glm::vec3& v) { return glm::vec3(glm::dvec3(v) / glm::length(glm::dvec3(v))); }

}  // namespace

Scene buildMeshScene(MeshData data, const Context& context) {
    if (data.indices.empty()) throw context.fail("contains no triangles");
    for (size_t i = 0; i < data.positions.size(); ++i)
        if (!isFinite(data.positions[i])) throw context.fail("vertex " + std::to_string(i) + " has a non-finite position");
    for (size_t i = 0; i < data.normals.size(); ++i)
        if (!isFinite(data.normals[i])) throw context.fail("vertex " + std::to_string(i) + " has a non-finite normal");
    for (size_t i = 0; i < data.colors.size(); ++i)
        if (!isFinite(data.colors[i])) throw context.fail("vertex " + std::to_string(i) + " has a non-finite colour");
    const bool normalsUsable = !data.normals.empty() && std::all_of(data.normals.begin(), data.normals.end(),
                                                                    [](const glm::vec3& n) { return glm::dot(n, n) > 1e-20f; });
    const bool hadNormals = !data.normals.empty();
    const bool withColors = !data.colors.empty() && context.options.vertexColors;
    Mesh mesh;
    mesh.vertices.resize(data.positions.size());
    for (size_t i = 0; i < data.positions.size(); ++i) {
        Vertex& vertex = mesh.vertices[i];
        vertex.position = data.positions[i];
        vertex.normal = normalsUsable ? unit(data.normals[i]) : glm::vec3(0.0f);
        vertex.uv = data.uvs.empty() ? glm::vec2(0.0f) : data.uvs[i];
        if (withColors) {
            const glm::vec3& color = data.colors[i];
            vertex.color = {colorByte(color.r), colorByte(color.g), colorByte(color.b), 255};
        }
    }
    mesh.indices = std::move(data.indices);
    data = {};
    // Split vertices copy their colour.
    if (!normalsUsable) {
        computeCreaseNormals(mesh);
        context.checkVertices(mesh.vertices.size());
        context.note(std::string(hadNormals ? "has zero-length normals" : "has no normals") +
                     "; computed angle-weighted normals, split at creases over " +
                     std::to_string(int(kDefaultCreaseAngleDegrees)) + " degrees");
    }
    Scene scene;
    // The colours alone make the albedo, as glTF's COLOR_0 does with a white base color factor.
    Material material;
    if (withColors) material.baseColorFactor = glm::vec4(1.0f);
    scene.materials.push_back(material);
    scene.meshes.push_back(std::move(mesh));
    scene.bounds = computeBounds(scene.meshes);
    return scene;
}

}  // namespace lw::meshfile

namespace lw {

Scene sceneFromMeshArrays(MeshArrays mesh, const std::string& label, const SceneLimits& limits, const LogCallback& log,
                          const ModelOptions& options) {
    const meshfile::Context context{label, limits, log, options};
    context.checkVertices(mesh.positions.size());
    if (mesh.indices.size() % 3 != 0) throw context.fail(std::to_string(mesh.indices.size()) + " indices, not 3 per triangle");
    context.checkTriangles(mesh.indices.size() / 3);
    const auto checkCount = [&](size_t count, const char* what) {
        if (count != 0 && count != mesh.positions.size())
            throw context.fail(std::to_string(count) + " " + what + " for " + std::to_string(mesh.positions.size()) +
                               " positions");
    };
    checkCount(mesh.normals.size(), "normals");
    checkCount(mesh.colors.size(), "colors");
    checkCount(mesh.uvs.size(), "uvs");
    for (size_t i = 0; i < mesh.indices.size(); ++i)
        if (mesh.indices[i] >= mesh.positions.size())
            throw context.fail("index " + std::to_string(i) + " is " + std::to_string(mesh.indices[i]) + ", not below " +
                               std::to_string(mesh.positions.size()) + " positions");
    return meshfile::buildMeshScene(std::move(mesh), context);
}

}  // namespace lw
