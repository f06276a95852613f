// The loaders of the public API: a model by name or path, glTF and the mesh formats (PLY,
// OBJ, STL) from a file or memory.
#include <algorithm>
#include <cctype>
#include <optional>

#include "lightwarp/error.hpp"
#include "lightwarp/scene.hpp"
#include "scene_gltf.hpp"
#include "scene_mesh_files.hpp"

namespace lw {

namespace {

std::string lowercaseExtension(const std::filesystem::path& path) {
    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return extension;
}

std::optional<MeshFormat> meshFormatOf(const std::string& extension) {
    if (extension == ".ply") return MeshFormat::Ply;
    if (extension == ".obj") return MeshFormat::Obj;
    if (extension == ".stl") return MeshFormat::Stl;
    return std::nullopt;
}

meshfile::MeshData readMesh(std::span<const unsigned char> bytes, MeshFormat format, const meshfile::Context& context) {
    if (bytes.empty()) throw context.fail("empty file");
    switch (format) {
        case MeshFormat::Ply: return meshfile::readPly(bytes, context);
        case MeshFormat::Obj: return meshfile::readObj(bytes, context);
        case MeshFormat::Stl: return meshfile::readStl(bytes, context);
    }
    throw context.fail("unknown mesh format");
}

}  // namespace

bool isModelFile(const std::filesystem::path& path) {
    const std::string extension = lowercaseExtension(path);
    return extension == ".gltf" || extension == ".glb" || meshFormatOf(extension).has_value();
}

std::string modelFileExtensions() { return ".gltf/.glb/.ply/.obj/.stl"; }

Scene loadModel(const std::string& nameOrPath, const LogCallback& log, const ModelOptions& options) {
    if (isProceduralModel(nameOrPath)) return makeProceduralModel(nameOrPath);
    const std::string extension = lowercaseExtension(nameOrPath);
    if (extension == ".gltf" || extension == ".glb") return loadGltf(nameOrPath, {}, log);
    if (meshFormatOf(extension)) return loadMeshFile(nameOrPath, {}, log, options);
    std::string names;
    for (const std::string& name : proceduralModelNames()) names += (names.empty() ? "" : ", ") + name;
    throw Error(nameOrPath + ": not a " + modelFileExtensions() + " file nor a procedural model (" + names + ")");
}

Scene loadMeshFile(const std::filesystem::path& file, const SceneLimits& limits, const LogCallback& log,
                   const ModelOptions& options) {
    const std::string label = file.string();
    const auto format = meshFormatOf(lowercaseExtension(file));
    if (!format) throw Error(label + ": expected a .ply, .obj or .stl file");
    const meshfile::Context context{label, limits, log, options};
    // The file's bytes are released before the mesh is built: at the peak, for a large scan.
    meshfile::MeshData mesh = readMesh(gltf::readBoundedFile(file, limits.maxFileBytes, label), *format, context);
    return meshfile::buildMeshScene(std::move(mesh), context);
}

Scene loadMeshFromMemory(std::span<const unsigned char> bytes, MeshFormat format, const std::string& label,
                         const SceneLimits& limits, const LogCallback& log, const ModelOptions& options) {
    const meshfile::Context context{label, limits, log, options};
    return meshfile::buildMeshScene(readMesh(bytes, format, context), context);
}

Scene loadGltf(const std::filesystem::path& file, const SceneLimits& limits, const LogCallback& log) {
    const std::string label = file.string();
    const std::string extension = lowercaseExtension(file);
    const bool binary = extension == ".glb";
    if (!binary && extension != ".gltf") throw Error(label + ": expected a .gltf or .glb file");
    const std::vector<unsigned char> bytes = gltf::readBoundedFile(file, gltf::maxFileBytes(limits), label);
    return loadGltfFromMemory(bytes, binary, file.has_parent_path() ? file.parent_path() : ".", label, limits, log);
}

Scene loadGltfFromMemory(std::span<const unsigned char> bytes, bool binary, const std::filesystem::path& modelFolder,
                         const std::string& label, const SceneLimits& limits, const LogCallback& log) {
    gltf::checkBeforeParsing(bytes, binary, limits, label);
    const tinygltf::Model model = gltf::parseInSandbox(bytes, binary, modelFolder, limits, label);
    return gltf::buildScene({model, label, log}, limits);
}

}  // namespace lw
