// The Scene of a mesh read from a PLY, OBJ or STL file: normals where the file has none,
// vertex colours as a base-color texture, the material a glTF mesh without one gets.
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

float linearFromSrgb(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }
float srgbFromLinear(float c) { return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f; }
uint8_t srgbByte(float c) { return uint8_t(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)); }

// The renderer reads colour only from base-color textures, so each triangle gets a block of
// 2x2 texels and its corners the centres of three of them: linear filtering between those
// centres interpolates the three colours across the triangle, as a vertex colour would be
// (in linear space, where the texture is filtered). The fourth texel, which the triangle's
// half of the block still weighs, continues that plane. Vertices are unshared for it.
// colorOf(vertex) is a vertex's colour. Returns false, leaving the mesh as it is, when the
// texture would exceed the limits.
template <typename ColorOf>
bool bakeVertexColors(Mesh& mesh, const ColorOf& colorOf, Scene& scene, const Context& context) {
    const uint64_t triangles = mesh.indices.size() / 3;
    const uint32_t maxSide = context.limits.maxTextureDimension & ~1u;
    const uint64_t blocksPerRow = std::min<uint64_t>(maxSide / 2, uint64_t(std::ceil(std::sqrt(double(triangles)))));
    const uint64_t blockRows = blocksPerRow == 0 ? 0 : (triangles + blocksPerRow - 1) / blocksPerRow;
    const uint64_t width = 2 * blocksPerRow, height = 2 * blockRows;
    if (width == 0 || height > maxSide || width * height > context.limits.maxTextureTexels ||
        3 * triangles > context.limits.maxVertices) {
        context.note("vertex colours of " + std::to_string(triangles) +
                     " triangles exceed the texture or vertex limits; they are ignored");
        return false;
    }
    TextureRGBA8 texture{uint32_t(width), uint32_t(height), std::vector<uint8_t>(width * height * 4, 255)};
    std::vector<Vertex> vertices(3 * triangles);
    const glm::vec2 texelSize(1.0f / float(width), 1.0f / float(height));
    for (uint64_t t = 0; t < triangles; ++t) {
        const uint64_t column = 2 * (t % blocksPerRow), row = 2 * (t / blocksPerRow);
        glm::vec3 corner[3];
        for (int k = 0; k < 3; ++k) corner[k] = colorOf(mesh.indices[3 * t + k]);
        const auto linear = [](const glm::vec3& c) {
            return glm::vec3(linearFromSrgb(c.r), linearFromSrgb(c.g), linearFromSrgb(c.b));
        };
        const glm::vec3 fourth = linear(corner[1]) + linear(corner[2]) - linear(corner[0]);
        const glm::vec3 block[4] = {corner[0], corner[1], corner[2],
                                    glm::vec3(srgbFromLinear(std::max(fourth.r, 0.0f)), srgbFromLinear(std::max(fourth.g, 0.0f)),
                                              srgbFromLinear(std::max(fourth.b, 0.0f)))};
        for (int k = 0; k < 4; ++k) {
            uint8_t* texel = &texture.texels[((row + k / 2) * width + column + k % 2) * 4];
            for (int channel = 0; channel < 3; ++channel) texel[channel] = srgbByte(block[k][channel]);
        }
        static constexpr glm::vec2 kOffsets[3] = {{0.5f, 0.5f}, {1.5f, 0.5f}, {0.5f, 1.5f}};
        for (int k = 0; k < 3; ++k) {
            Vertex vertex = mesh.vertices[mesh.indices[3 * t + k]];
            vertex.uv = (glm::vec2(float(column), float(row)) + kOffsets[k]) * texelSize;
            vertices[3 * t + k] = vertex;
            mesh.indices[3 * t + k] = uint32_t(3 * t + k);
        }
    }
    mesh.vertices = std::move(vertices);
    Material material;
    material.baseColorFactor = glm::vec4(1.0f);
    material.baseColorTexture = int(scene.textures.size());
    material.wrapU = material.wrapV = TextureWrap::ClampToEdge;
    scene.textures.push_back(std::move(texture));
    mesh.material = uint32_t(scene.materials.size());
    scene.materials.push_back(material);
    return true;
}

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
    const bool normalsUsable = !data.normals.empty() && std::all_of(data.normals.begin(), data.normals.end(),
                                                                    [](const glm::vec3& n) { return glm::dot(n, n) > 1e-20f; });
    const bool hadNormals = !data.normals.empty();
    Mesh mesh;
    mesh.vertices.resize(data.positions.size());
    for (size_t i = 0; i < data.positions.size(); ++i) {
        mesh.vertices[i] = {data.positions[i], normalsUsable ? unit(data.normals[i]) : glm::vec3(0.0f),
                            data.uvs.empty() ? glm::vec2(0.0f) : data.uvs[i]};
    }
    data.positions = {};
    data.normals = {};
    data.uvs = {};
    mesh.indices = std::move(data.indices);
    // Normals first, on the shared vertices: the colours' texture unshares them.
    std::vector<uint32_t> sourceVertex;
    if (!normalsUsable) {
        sourceVertex = computeCreaseNormals(mesh);
        context.checkVertices(mesh.vertices.size());
        context.note(std::string(hadNormals ? "has zero-length normals" : "has no normals") +
                     "; computed angle-weighted normals, split at creases over " +
                     std::to_string(int(kDefaultCreaseAngleDegrees)) + " degrees");
    }
    Scene scene;
    const auto colorOf = [&](uint32_t vertex) { return data.colors[sourceVertex.empty() ? vertex : sourceVertex[vertex]]; };
    const bool colorsBaked =
        !data.colors.empty() && context.options.vertexColors && bakeVertexColors(mesh, colorOf, scene, context);
    if (!colorsBaked) scene.materials.emplace_back();
    scene.meshes.push_back(std::move(mesh));
    scene.bounds = computeBounds(scene.meshes);
    return scene;
}

}  // namespace lw::meshfile
