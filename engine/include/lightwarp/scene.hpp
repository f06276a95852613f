#pragma once
// CPU-side scene input: triangle meshes flattened into world space, their materials and
// base-color textures, from glTF, PLY, OBJ or STL files or from built-in procedural models.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "lightwarp/log.hpp"

namespace lw {

struct Vertex {
    glm::vec3 position;
    glm::vec3 normal;  // unit length
    glm::vec2 uv;      // glTF convention: (0,0) is the top-left texel
    // sRGB-encoded RGBA8, as scanners write it; multiplies the material's base color. Alpha
    // is carried but unused. White leaves the material as it is.
    glm::u8vec4 color{255};
};

// Triangle list in world space; triangles wind counter-clockwise seen from the side
// their normals point to.
struct Mesh {
    std::vector<Vertex> vertices;
    std::vector<uint32_t> indices;  // always present, 3 per triangle
    uint32_t material = 0;          // index into Scene::materials
};

// 8-bit RGBA, rows top to bottom; base-color texels are sRGB-encoded.
struct TextureRGBA8 {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<uint8_t> texels;  // width * height * 4
};

// How a texture coordinate outside [0, 1] reads (glTF sampler wrapS / wrapT).
enum class TextureWrap { Repeat, ClampToEdge, MirroredRepeat };

// The metallic-roughness subset the renderer uses. The defaults describe the neutral
// dielectric given to primitives without a material.
struct Material {
    glm::vec4 baseColorFactor{0.8f, 0.8f, 0.8f, 1.0f};
    int baseColorTexture = -1;  // index into Scene::textures, -1 for none
    float metallic = 0.0f;
    float roughness = 0.5f;
    // Of baseColorTexture, from its glTF sampler (glTF's default: repeat).
    TextureWrap wrapU = TextureWrap::Repeat, wrapV = TextureWrap::Repeat;
    // glTF's doubleSided: false means back faces are culled (GBuffer's default `cull`).
    bool doubleSided = false;
};

struct Bounds {
    glm::vec3 min{0.0f};
    glm::vec3 max{0.0f};
    glm::vec3 center() const { return 0.5f * (min + max); }
    // Radius of the sphere around center() that encloses the box.
    float radius() const { return 0.5f * glm::length(max - min); }
};

struct Scene {
    std::vector<Mesh> meshes;
    std::vector<Material> materials;  // never empty once loaded
    std::vector<TextureRGBA8> textures;
    Bounds bounds;
    size_t triangleCount() const;
};

// Caps checked before anything is allocated for an untrusted file.
struct SceneLimits {
    uint64_t maxFileBytes = uint64_t(1) << 30;  // the model and each file it references
    uint64_t maxVertices = 50'000'000;          // all meshes together, after instancing
    uint64_t maxTriangles = 100'000'000;
    uint32_t maxTextureDimension = 16384;
    uint64_t maxTextureTexels = uint64_t(1) << 28;  // all textures together (1 GiB of RGBA8)
    uint64_t maxJsonBytes = uint64_t(256) << 20;    // the .gltf text or the GLB JSON chunk
    uint32_t maxNodeDepth = 1024;                   // root nodes are at depth 1
};

// Loads a .gltf (embedded data: URIs or files next to it) or .glb file. Only triangle
// lists are kept. Throws lw::Error("<file>: <what>") for anything malformed, unsafe or
// over the limits. What it changes or skips (computed normals, skipped primitives, an
// ignored texture) goes to `log` as LogLevel::Note with the file as source.
Scene loadGltf(const std::filesystem::path& file, const SceneLimits& limits = {}, const LogCallback& log = {});
// The same from bytes in memory (a GLB when `binary`, else glTF JSON); relative URIs
// resolve in `folder`, and errors and notes name `label`.
Scene loadGltfFromMemory(std::span<const unsigned char> bytes, bool binary, const std::filesystem::path& folder,
                         const std::string& label, const SceneLimits& limits = {}, const LogCallback& log = {});

// The mesh file formats read by loadMeshFile (docs/scene.md): one mesh each, no materials.
enum class MeshFormat { Ply, Obj, Stl };

// Choices about what a mesh file offers.
struct ModelOptions {
    // PLY and OBJ per-vertex colours become the albedo (Vertex::color, with base color
    // factor 1); false leaves them white, with the neutral default material.
    bool vertexColors = true;
};

// Loads a .ply (ASCII or binary), .obj or .stl (ASCII or binary) file as one mesh with the
// default material, the way loadGltf loads a glTF mesh without a material. Meshes without
// normals get crease-split angle-weighted normals (computeCreaseNormals). Throws
// lw::Error("<file>: <what>") on one line for anything malformed or over the limits; notes
// go to `log`. OBJ `mtllib` is ignored: nothing but the file itself is read.
Scene loadMeshFile(const std::filesystem::path& file, const SceneLimits& limits = {}, const LogCallback& log = {},
                   const ModelOptions& options = {});
// The same from bytes in memory; errors and notes name `label`.
Scene loadMeshFromMemory(std::span<const unsigned char> bytes, MeshFormat format, const std::string& label,
                         const SceneLimits& limits = {}, const LogCallback& log = {}, const ModelOptions& options = {});

// One indexed triangle mesh as arrays: what the mesh file readers produce, and what a host
// gives (the Python module's lightwarp.Mesh). normals, colors and uvs are empty or one per
// position; colours are sRGB-encoded, in [0, 1].
struct MeshArrays {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::vec3> colors;
    std::vector<glm::vec2> uvs;
    std::vector<uint32_t> indices;  // 3 per triangle
};
// The Scene of a host's arrays, made as a mesh file's is (loadMeshFile: the default material,
// normals computed when absent or zero, the colours as the albedo per `options`). Throws
// lw::Error("<label>: <what>") for sizes that do not match, indices out of range, non-finite
// values, no triangles or counts over the limits.
Scene sceneFromMeshArrays(MeshArrays mesh, const std::string& label, const SceneLimits& limits = {}, const LogCallback& log = {},
                          const ModelOptions& options = {});

// Built-in models that need no files: see proceduralModelNames() and docs/scene.md.
Scene makeProceduralModel(std::string_view name);
bool isProceduralModel(std::string_view name);
std::vector<std::string> proceduralModelNames();
// The `bumpy` model tessellated into about `triangles` triangles (at least 8): meshes of any
// size for sweeps over triangle count (`lightwarp profile --sweep triangles`).
Scene makeBumpyModel(uint64_t triangles);

// A procedural model name, or a path to a .gltf, .glb, .ply, .obj or .stl file.
Scene loadModel(const std::string& nameOrPath, const LogCallback& log = {}, const ModelOptions& options = {});
// Whether loadModel reads files with this path's extension (case-insensitive).
bool isModelFile(const std::filesystem::path& path);
// The extensions of isModelFile, for messages: ".gltf/.glb/.ply/.obj/.stl".
std::string modelFileExtensions();

// Replaces the normals of a mesh by smooth area-weighted vertex normals; vertices that
// share a position exactly share the normal, so seams and triangle soups shade smoothly.
void computeSmoothNormals(Mesh& mesh);

// Replaces the normals of a mesh by angle-weighted vertex normals over the triangles around
// each position (vertices at bitwise-equal positions count as one). The triangles there are
// clustered by normal, a triangle joining the first cluster whose first triangle lies within
// creaseAngleDegrees of it, and a vertex in several clusters is split, one copy per further
// cluster (appended), so that both sides of a crease keep their normals. Vertices of no
// triangle get +Z. A copy keeps the other attributes of its vertex (uv, colour).
inline constexpr float kDefaultCreaseAngleDegrees = 60.0f;
void computeCreaseNormals(Mesh& mesh, float creaseAngleDegrees = kDefaultCreaseAngleDegrees);

// Applies an affine transform: normals by the inverse transpose, renormalized; the
// winding is flipped when the transform mirrors.
void transformMesh(Mesh& mesh, const glm::mat4& transform);

Bounds computeBounds(const std::vector<Mesh>& meshes);

// Turns a scene modelled with +Z up (some scans, such as nefertiti.glb, though glTF says +Y)
// into +Y up: a rotation of -90 degrees about X, (x, y, z) -> (x, z, -y). Its front (-Y) then
// faces +Z, where frameBounds puts the camera, and an environment map's zenith is above it.
void turnZUpToYUp(Scene& scene);

}  // namespace lw
