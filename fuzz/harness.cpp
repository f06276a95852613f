#include "harness.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <optional>
#include <stdexcept>

#include "lighting_pass.hpp"
#include "lightwarp/environment_sampling.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/node_graph.hpp"
#include "lightwarp/scene.hpp"
#include "lightwarp/shader.hpp"

namespace lw::fuzz {
namespace {

namespace fs = std::filesystem;

// Far smaller than the defaults, so that an input right at a limit (which the fuzzer
// soon finds: a header is a few bytes) costs milliseconds and fits its memory cap; the
// checks are the same code.
SceneLimits sceneLimits() {
    SceneLimits limits;
    limits.maxFileBytes = 16u << 20;
    limits.maxVertices = 1'000'000;
    limits.maxTriangles = 1'000'000;
    limits.maxTextureDimension = 1024;
    limits.maxTextureTexels = 1u << 20;
    limits.maxJsonBytes = 16u << 20;
    return limits;
}

ImageLoadLimits imageLimits() { return {1024, 1024, 1024 * 512}; }

void require(bool condition, const std::string& what) {
    if (!condition) throw std::logic_error("invariant broken: " + what);
}

std::string_view text(std::span<const uint8_t> bytes) { return {reinterpret_cast<const char*>(bytes.data()), bytes.size()}; }

bool validName(std::string_view name) {
    if (name.empty() || name.size() > 64 || name.front() == '/' || name.back() == '/') return false;
    if (name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-/ ") != std::string_view::npos)
        return false;
    for (size_t start = 0; start <= name.size();) {
        const size_t end = std::min(name.find('/', start), name.size());
        const std::string_view part = name.substr(start, end - start);
        if (part.empty() || part == "." || part == "..") return false;
        start = end + 1;
    }
    return true;
}

// A folder of this process, emptied for each input.
// LIGHTWARP_FUZZ_SCRATCH names it for a repeatable run (scripts/fuzz.sh: the paths reach error
// messages and so the coverage); otherwise a fresh temporary folder.
// Never destroyed: the exit handler that removes a temporary one runs after the destructors of
// statics whose initialization it was registered in, so it must not read a destroyed path.
const fs::path& scratchFolder() {
    static const fs::path* const folder = [] {
        if (const char* fixed = std::getenv("LIGHTWARP_FUZZ_SCRATCH"); fixed && *fixed) {
            fs::create_directories(fixed);
            return new fs::path(fixed);
        }
        std::string pattern = (fs::temp_directory_path() / "lightwarp-fuzz-XXXXXX").string();
        if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a scratch folder in " + pattern);
        std::atexit([] {
            std::error_code error;
            fs::remove_all(scratchFolder(), error);
        });
        return new fs::path(pattern);
    }();
    return *folder;
}

// Writes the files of the input into the emptied scratch folder; returns the main file.
fs::path writeFiles(std::span<const uint8_t> input, const std::string& mainName) {
    const fs::path& folder = scratchFolder();
    for (const fs::directory_entry& entry : fs::directory_iterator(folder)) fs::remove_all(entry.path());
    fs::path mainFile;
    for (const InputFile& file : splitFiles(input, mainName)) {
        const fs::path path = folder / file.name;
        std::error_code error;
        fs::create_directories(path.parent_path(), error);
        std::ofstream(path, std::ios::binary)
            .write(reinterpret_cast<const char*>(file.bytes.data()), std::streamsize(file.bytes.size()));
        if (mainFile.empty()) mainFile = path;
    }
    return mainFile;
}

bool isGlb(std::span<const uint8_t> bytes) { return text(bytes).substr(0, 4) == "glTF"; }

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// What the renderer relies on in a loaded scene.
void checkScene(const Scene& scene) {
    require(!scene.materials.empty(), "a scene has a material");
    for (const Mesh& mesh : scene.meshes) {
        require(mesh.indices.size() % 3 == 0, "whole triangles");
        require(mesh.material < scene.materials.size(), "mesh material exists");
        for (uint32_t index : mesh.indices) require(index < mesh.vertices.size(), "index within the vertices");
        for (const Vertex& vertex : mesh.vertices) {
            require(finite(vertex.position), "finite position");
            require(std::abs(glm::length(vertex.normal) - 1.0f) < 1e-3f, "unit normal");
            require(std::isfinite(vertex.uv.x) && std::isfinite(vertex.uv.y), "finite uv");
        }
    }
    for (const Material& material : scene.materials) {
        require(material.baseColorTexture >= -1 && material.baseColorTexture < int(scene.textures.size()),
                "material texture exists");
    }
    for (const TextureRGBA8& texture : scene.textures) {
        require(texture.width > 0 && texture.height > 0, "texture not empty");
        require(texture.texels.size() == size_t(texture.width) * texture.height * 4, "texel count");
    }
    require(finite(scene.bounds.min) && finite(scene.bounds.max), "finite bounds");
}

void gltfMemory(std::span<const uint8_t> input) {
    // External references resolve in the (empty) scratch folder.
    checkScene(loadGltfFromMemory(input, isGlb(input), scratchFolder(), "fuzz", sceneLimits()));
}

void gltfFiles(std::span<const uint8_t> input) {
    checkScene(loadGltf(writeFiles(input, isGlb(input) ? "model.glb" : "model.gltf"), sceneLimits()));
}

// The mesh formats read no other file: the bytes alone, as loadMeshFile reads them.
template <MeshFormat format>
void meshFile(std::span<const uint8_t> input) {
    checkScene(loadMeshFromMemory(input, format, "fuzz", sceneLimits()));
}

void environmentMap(std::span<const uint8_t> input) {
    static constexpr std::string_view exrMagic("\x76\x2f\x31\x01", 4);
    const fs::path file = writeFiles(input, text(input).substr(0, 4) == exrMagic ? "map.exr" : "map.hdr");
    // What EnvironmentMap::load does before the GPU upload, then the sampling tables.
    const ImageRGBA32F map = loadImageRGBA32F(file, imageLimits());
    require(map.texels.size() == size_t(map.width) * map.height * 4, "texel count");
    for (float value : map.texels) require(value >= 0.0f && value <= std::numeric_limits<float>::max(), "sanitized value");
    requireLatLong(map, file);
    const EnvironmentDistribution distribution(map);
    // Inside the square: a sample at a pole (v = 0 or 1) has an infinite density per steradian.
    for (const glm::dvec2 xi : {glm::dvec2(0.25, 0.5), glm::dvec2(0.5, 0.25), glm::dvec2(0.99, 0.9)}) {
        const EnvironmentDistribution::Sample sample = distribution.sample(xi);
        require(sample.uv.x >= 0.0 && sample.uv.x <= 1.0 && sample.uv.y >= 0.0 && sample.uv.y <= 1.0, "sample in the map");
        require(std::isfinite(sample.pdf) && sample.pdf > 0.0, "finite positive density");
    }
}

// A saved graph reloads to itself.
void graphJson(std::span<const uint8_t> input) {
    const NodeGraph graph = NodeGraph::parse(text(input), "fuzz.json");
    const std::string saved = graph.toJson().dump();
    require(NodeGraph::parse(saved, "saved").toJson().dump() == saved, "a saved graph reloads unchanged");
}

// Each line is one `--set node.param=value` on a graph holding one node of every type,
// named after its type; the first rejection is rethrown once every line has been tried.
void setParam(std::span<const uint8_t> input) {
    std::optional<Error> firstRejection;
    NodeGraph graph;
    for (const NodeTypeInfo* type : NodeRegistry::instance().types()) graph.addNode(type->type, type->type);
    const std::string_view lines = text(input);
    for (size_t start = 0; start < lines.size();) {
        const size_t end = std::min(lines.find('\n', start), lines.size());
        const std::string assignment(lines.substr(start, end - start));
        start = end + 1;
        try {
            graph.setParam(assignment, "");
        } catch (const Error& error) {
            if (!firstRejection) firstRejection = error;
            continue;
        }
        for (const auto& node : graph.nodes()) {
            for (const auto& [name, value] : node->params().items()) {
                require(!node->setParam(name, nlohmann::json(value)), "a stored value is canonical");
            }
            if (node->params().contains("lights")) {
                try {
                    parseLights(node->params()["lights"], node->name());
                } catch (const Error&) {
                }
            }
        }
    }
    if (firstRejection) throw *firstRejection;
}

void shaderIncludes(std::span<const uint8_t> input) {
    const fs::path file = writeFiles(input, "main.comp");
    ShaderCompiler compiler({file.parent_path()}, {});
    const ShaderBinary binary = compiler.compile(file.filename());
    require(!binary.spirv.empty(), "SPIR-V produced");
}

constexpr std::array kTargets{
    Target{"gltf_memory", &gltfMemory},
    Target{"gltf_files", &gltfFiles},
    Target{"environment_map", &environmentMap},
    Target{"graph_json", &graphJson},
    Target{"set_param", &setParam},
    Target{"shader_includes", &shaderIncludes},
    Target{"mesh_ply", &meshFile<MeshFormat::Ply>},
    Target{"mesh_obj", &meshFile<MeshFormat::Obj>},
    Target{"mesh_stl", &meshFile<MeshFormat::Stl>},
};

}  // namespace

std::span<const Target> targets() { return kTargets; }

const Target& target(std::string_view name) {
    for (const Target& candidate : kTargets)
        if (candidate.name == name) return candidate;
    throw std::invalid_argument("no fuzz target named " + std::string(name));
}

std::vector<InputFile> splitFiles(std::span<const uint8_t> input, const std::string& mainName) {
    static constexpr std::string_view kMarker = "\n@@file ";
    const std::string_view all = text(input);
    std::vector<InputFile> files;
    size_t end = std::min(all.find(kMarker), all.size());
    files.push_back({mainName, input.first(end)});
    while (end < all.size()) {
        const size_t nameStart = end + kMarker.size();
        const size_t nameEnd = std::min(all.find('\n', nameStart), all.size());
        const size_t contentStart = std::min(nameEnd + 1, all.size());
        end = std::min(all.find(kMarker, contentStart), all.size());
        const std::string_view name = all.substr(nameStart, nameEnd - nameStart);
        if (validName(name) && name != mainName) {
            files.push_back({std::string(name), input.subspan(contentStart, end - contentStart)});
        }
    }
    return files;
}

}  // namespace lw::fuzz
