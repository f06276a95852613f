// The loaders of the public API: a model by name or path, and glTF from a file or memory.
#include <algorithm>
#include <cctype>

#include "lightwarp/error.hpp"
#include "lightwarp/scene.hpp"
#include "scene_gltf.hpp"

namespace lw {

namespace {

std::string lowercaseExtension(const std::filesystem::path& path) {
    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return extension;
}

}  // namespace

Scene loadModel(const std::string& nameOrPath, const LogCallback& log) {
    if (isProceduralModel(nameOrPath)) return makeProceduralModel(nameOrPath);
    const std::string extension = lowercaseExtension(nameOrPath);
    if (extension == ".gltf" || extension == ".glb") return loadGltf(nameOrPath, {}, log);
    std::string names;
    for (const std::string& name : proceduralModelNames()) names += (names.empty() ? "" : ", ") + name;
    throw Error(nameOrPath + ": not a .gltf/.glb file nor a procedural model (" + names + ")");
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
