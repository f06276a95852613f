// glTF 2.0 input. The file is untrusted: every reference tinygltf would follow is
// vetted first (URIs, buffer views, GLB chunks), tinygltf only reaches the file system
// through callbacks confined to the model's folder, and every accessor is range-checked
// before it is read.
#include "lightwarp/scene.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numeric>
#include <optional>
#include <set>
#include <span>
#include <unordered_map>

#include <tiny_gltf.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>

#include "lightwarp/error.hpp"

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

Scene loadModel(const std::string& nameOrPath, const LogCallback& log) {
    if (isProceduralModel(nameOrPath)) return makeProceduralModel(nameOrPath);
    std::string extension = std::filesystem::path(nameOrPath).extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (extension == ".gltf" || extension == ".glb") return loadGltf(nameOrPath, {}, log);
    std::string names;
    for (const std::string& name : proceduralModelNames()) names += (names.empty() ? "" : ", ") + name;
    throw Error(nameOrPath + ": not a .gltf/.glb file nor a procedural model (" + names + ")");
}

namespace {

using json = nlohmann::json;

// What tinygltf's file callbacks may touch, and the first refusal they met (callbacks
// report through return values, so the message waits here).
struct FolderAccess {
    std::filesystem::path folder;  // canonical
    uint64_t maxFileBytes;
    std::string error;
};

struct ImageBudget {
    const SceneLimits* limits;
    uint64_t texels = 0;
    std::string error;
};

std::string oneLine(std::string text) {
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    for (size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at)) text.replace(at, 1, "; ");
    return text;
}

// tinygltf takes 32-bit lengths.
uint64_t maxFileBytes(const SceneLimits& limits) {
    return std::min<uint64_t>(limits.maxFileBytes, std::numeric_limits<uint32_t>::max());
}

std::vector<unsigned char> readBoundedFile(const std::filesystem::path& path, uint64_t maxBytes, const std::string& label) {
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error)) throw Error(label + ": cannot open: not a regular file");
    const uint64_t size = std::filesystem::file_size(path, error);
    if (error) throw Error(label + ": cannot read size: " + error.message());
    if (size > maxBytes) {
        throw Error(label + ": file of " + std::to_string(size) + " bytes exceeds the limit of " + std::to_string(maxBytes) +
                    " bytes");
    }
    std::ifstream stream(path, std::ios::binary);
    std::vector<unsigned char> bytes(size);
    if (!stream.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size))) {
        throw Error(label + ": cannot read");
    }
    return bytes;
}

// Accepts data: URIs and plain relative file names; tinygltf percent-decodes file URIs
// before opening them, so the decoded form is what is judged.
void checkUri(const std::string& uri, const std::string& label) {
    if (uri.empty() || uri.rfind("data:", 0) == 0) return;
    std::string decoded;
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '+') {
            decoded += ' ';
        } else if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(uint8_t(uri[i + 1])) &&
                   std::isxdigit(uint8_t(uri[i + 2]))) {
            decoded += char(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
            i += 2;
        } else {
            decoded += uri[i];
        }
    }
    const std::string quoted = "URI '" + uri + "'";
    if (decoded.empty()) return;
    if (decoded.find('\0') != std::string::npos) throw Error(label + ": " + quoted + " contains a NUL byte");
    const size_t colon = decoded.find(':');
    const size_t schemeEnd = decoded.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789+-.");
    if (colon != std::string::npos && colon == schemeEnd && colon > 0) {
        throw Error(label + ": " + quoted + " has scheme '" + decoded.substr(0, colon + 1) +
                    "'; only data: URIs and relative file names are allowed");
    }
    if (decoded.front() == '/' || decoded.front() == '\\') {
        throw Error(label + ": " + quoted + " is an absolute path; only files in the model's folder are allowed");
    }
    size_t start = 0;
    while (start <= decoded.size()) {
        const size_t end = std::min(decoded.find_first_of("/\\", start), decoded.size());
        if (decoded.compare(start, end - start, "..") == 0) {
            throw Error(label + ": " + quoted + " leaves the model's folder through '..'");
        }
        start = end + 1;
    }
}

uint64_t unsignedMember(const json& object, const char* key, std::optional<uint64_t> fallback, const std::string& where,
                        const std::string& label) {
    const auto found = object.find(key);
    if (found == object.end()) {
        if (fallback) return *fallback;
        throw Error(label + ": " + where + " has no '" + key + "'");
    }
    if (!found->is_number_unsigned()) throw Error(label + ": " + where + " has a '" + key + "' that is not an unsigned integer");
    return found->get<uint64_t>();
}

const json& arrayMember(const json& document, const char* key, const std::string& label) {
    static const json empty = json::array();
    const auto found = document.find(key);
    if (found == document.end()) return empty;
    if (!found->is_array()) throw Error(label + ": '" + key + "' is not an array");
    return *found;
}

// The checks tinygltf itself skips while parsing: where files come from, and that an
// image's bufferView lies inside its buffer (tinygltf reads it before returning).
void checkReferences(const json& document, const std::string& label) {
    if (!document.is_object()) throw Error(label + ": the JSON root is not an object");
    std::vector<uint64_t> bufferLengths;
    for (const json& buffer : arrayMember(document, "buffers", label)) {
        const std::string where = "buffer " + std::to_string(bufferLengths.size());
        if (!buffer.is_object()) throw Error(label + ": " + where + " is not an object");
        bufferLengths.push_back(unsignedMember(buffer, "byteLength", std::nullopt, where, label));
        if (const auto uri = buffer.find("uri"); uri != buffer.end() && uri->is_string()) checkUri(*uri, label);
    }
    const json& views = arrayMember(document, "bufferViews", label);
    for (size_t i = 0; i < views.size(); ++i) {
        const std::string where = "bufferView " + std::to_string(i);
        if (!views[i].is_object()) throw Error(label + ": " + where + " is not an object");
        const uint64_t buffer = unsignedMember(views[i], "buffer", std::nullopt, where, label);
        const uint64_t offset = unsignedMember(views[i], "byteOffset", 0, where, label);
        const uint64_t length = unsignedMember(views[i], "byteLength", std::nullopt, where, label);
        if (buffer >= bufferLengths.size()) throw Error(label + ": " + where + " refers to a missing buffer");
        if (offset > bufferLengths[buffer] || length > bufferLengths[buffer] - offset) {
            throw Error(label + ": " + where + " extends past the end of buffer " + std::to_string(buffer));
        }
    }
    const json& images = arrayMember(document, "images", label);
    for (size_t i = 0; i < images.size(); ++i) {
        const std::string where = "image " + std::to_string(i);
        if (!images[i].is_object()) throw Error(label + ": " + where + " is not an object");
        if (const auto uri = images[i].find("uri"); uri != images[i].end() && uri->is_string()) checkUri(*uri, label);
        if (images[i].contains("bufferView") &&
            unsignedMember(images[i], "bufferView", std::nullopt, where, label) >= views.size()) {
            throw Error(label + ": " + where + " refers to a missing bufferView");
        }
    }
}

// tinygltf converts "extras" and "extensions" recursively; bounding the nesting depth
// keeps a hostile document from overflowing the stack.
void checkNestingDepth(std::span<const unsigned char> text, const std::string& label) {
    constexpr int maxDepth = 64;
    int depth = 0;
    bool inString = false;
    for (size_t i = 0; i < text.size(); ++i) {
        const unsigned char c = text[i];
        if (inString) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > maxDepth) throw Error(label + ": JSON nesting deeper than " + std::to_string(maxDepth) + " levels");
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
}

// Returns the JSON chunk and checks that every chunk fits in the file.
std::span<const unsigned char> glbJsonChunk(std::span<const unsigned char> file, const std::string& label) {
    const auto word = [&](size_t offset) {
        uint32_t value;
        std::memcpy(&value, file.data() + offset, 4);
        return value;  // GLB is little-endian, as is every target of this engine
    };
    if (file.size() < 12) throw Error(label + ": truncated GLB: " + std::to_string(file.size()) + " bytes, no header");
    if (std::memcmp(file.data(), "glTF", 4) != 0) throw Error(label + ": not a GLB file (bad magic)");
    if (word(4) != 2) throw Error(label + ": GLB version " + std::to_string(word(4)) + " is not supported (expected 2)");
    const uint64_t length = word(8);
    if (length > file.size()) {
        throw Error(label + ": truncated GLB: header declares " + std::to_string(length) + " bytes, file has " +
                    std::to_string(file.size()));
    }
    std::span<const unsigned char> jsonChunk;
    for (uint64_t offset = 12, index = 0; offset < length; ++index) {
        if (length - offset < 8) throw Error(label + ": truncated GLB: chunk " + std::to_string(index) + " has no header");
        const uint64_t chunkLength = word(offset);
        const uint32_t chunkType = word(offset + 4);
        if (chunkLength > length - offset - 8) {
            throw Error(label + ": GLB chunk " + std::to_string(index) + " declares " + std::to_string(chunkLength) +
                        " bytes but only " + std::to_string(length - offset - 8) + " remain");
        }
        if (index == 0) {
            if (chunkType != 0x4E4F534Au) throw Error(label + ": the first GLB chunk is not JSON");
            jsonChunk = file.subspan(offset + 8, chunkLength);
        }
        offset += 8 + chunkLength;
    }
    if (jsonChunk.empty()) throw Error(label + ": GLB has no JSON chunk");
    return jsonChunk;
}

bool startsWith(const std::filesystem::path& path, const std::filesystem::path& folder) {
    const auto [folderEnd, pathAt] = std::mismatch(folder.begin(), folder.end(), path.begin(), path.end());
    return folderEnd == folder.end() && pathAt != path.end();
}

std::optional<std::filesystem::path> insideFolder(const std::string& path, const FolderAccess& access) {
    std::error_code error;
    const std::filesystem::path resolved = std::filesystem::weakly_canonical(path, error);
    if (error || !startsWith(resolved, access.folder)) return std::nullopt;
    return resolved;
}

bool fileExistsInFolder(const std::string& path, void* userData) {
    FolderAccess& access = *static_cast<FolderAccess*>(userData);
    std::error_code error;
    if (const auto resolved = insideFolder(path, access)) return std::filesystem::is_regular_file(*resolved, error);
    // tinygltf also probes the working directory; only a name inside the folder that
    // resolves elsewhere (a symbolic link) is worth reporting.
    if (startsWith(std::filesystem::path(path).lexically_normal(), access.folder) && std::filesystem::exists(path, error) &&
        access.error.empty()) {
        access.error = "'" + path + "' resolves outside the model's folder";
    }
    return false;
}

std::string unexpandedPath(const std::string& path, void*) { return path; }

bool readFileInFolder(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* userData) {
    FolderAccess& access = *static_cast<FolderAccess*>(userData);
    const auto resolved = insideFolder(path, access);
    try {
        if (!resolved) throw Error("'" + path + "' resolves outside the model's folder");
        *out = readBoundedFile(*resolved, access.maxFileBytes, resolved->string());
        return true;
    } catch (const Error& error) {
        if (access.error.empty()) access.error = error.what();
        if (err) *err = error.what();
        return false;
    }
}

bool refuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "writing is not allowed";
    return false;
}

// Width and height from a PNG or JPEG header, read before anything is decoded.
std::optional<std::pair<uint32_t, uint32_t>> imageDimensions(const unsigned char* bytes, size_t size) {
    const auto bigEndian = [&](size_t at, size_t count) {
        uint32_t value = 0;
        for (size_t i = 0; i < count; ++i) value = value << 8 | bytes[at + i];
        return value;
    };
    static constexpr unsigned char pngSignature[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    if (size >= 24 && std::memcmp(bytes, pngSignature, 8) == 0 && std::memcmp(bytes + 12, "IHDR", 4) == 0) {
        return std::pair{bigEndian(16, 4), bigEndian(20, 4)};
    }
    if (size < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8) return std::nullopt;
    for (size_t at = 2; at + 4 <= size;) {
        if (bytes[at] != 0xFF) return std::nullopt;
        const unsigned char marker = bytes[at + 1];
        if (marker == 0xFF) {  // fill byte
            ++at;
            continue;
        }
        if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // markers without a length
            at += 2;
            continue;
        }
        const bool startOfFrame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
        if (startOfFrame) {
            if (at + 9 > size) return std::nullopt;
            return std::pair{bigEndian(at + 7, 2), bigEndian(at + 5, 2)};
        }
        const uint32_t segmentLength = bigEndian(at + 2, 2);
        if (segmentLength < 2) return std::nullopt;
        at += 2 + segmentLength;
    }
    return std::nullopt;
}

bool loadImageWithinLimits(tinygltf::Image* image, const int imageIndex, std::string* err, std::string* warn, int requiredWidth,
                           int requiredHeight, const unsigned char* bytes, int size, void* userData) {
    ImageBudget& budget = *static_cast<ImageBudget*>(userData);
    const std::string where = "image " + std::to_string(imageIndex);
    const auto dimensions = imageDimensions(bytes, size_t(std::max(size, 0)));
    std::string problem;
    if (!dimensions) {
        problem = where + " is neither a PNG nor a JPEG file";
    } else if (const auto [width, height] = *dimensions; width == 0 || height == 0 ||
                                                         width > budget.limits->maxTextureDimension ||
                                                         height > budget.limits->maxTextureDimension) {
        problem = where + " is " + std::to_string(width) + "x" + std::to_string(height) +
                  ", outside the texture dimension limit of 1.." + std::to_string(budget.limits->maxTextureDimension);
    } else if (budget.texels + uint64_t(width) * height > budget.limits->maxTextureTexels) {
        problem = where + " exceeds the limit of " + std::to_string(budget.limits->maxTextureTexels) + " texels for all textures";
    } else {
        budget.texels += uint64_t(width) * height;
        return tinygltf::LoadImageData(image, imageIndex, err, warn, requiredWidth, requiredHeight, bytes, size, nullptr);
    }
    if (budget.error.empty()) budget.error = problem;
    if (err) *err += problem;
    return false;
}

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

class SceneBuilder {
public:
    SceneBuilder(const tinygltf::Model& model, std::string label, const SceneLimits& limits, const LogCallback& log)
        : model_(model), label_(std::move(label)), limits_(limits), log_(log), textureOfImage_(model.images.size(), -1) {}

    Scene build() {
        for (size_t i = 0; i < model_.materials.size(); ++i) scene_.materials.push_back(convertMaterial(i));
        for (const auto& [nodeIndex, transform] : meshNodes()) {
            const tinygltf::Mesh& mesh = model_.meshes[size_t(model_.nodes[nodeIndex].mesh)];
            for (const tinygltf::Primitive& primitive : mesh.primitives) {
                if (primitive.mode != TINYGLTF_MODE_TRIANGLES) {
                    ++skippedPrimitives_;
                    continue;
                }
                addPrimitive(primitive, size_t(model_.nodes[nodeIndex].mesh), transform);
            }
        }
        if (skippedPrimitives_ > 0)
            note("skipped " + std::to_string(skippedPrimitives_) + " primitives that are not triangle lists");
        if (scene_.meshes.empty()) throw fail("contains no triangle meshes");
        if (scene_.materials.empty()) scene_.materials.emplace_back();
        scene_.bounds = computeBounds(scene_.meshes);
        return std::move(scene_);
    }

private:
    Error fail(const std::string& what) const { return Error(label_ + ": " + what); }
    void note(std::string what) const {
        if (log_) log_({LogLevel::Note, label_, std::move(what)});
    }

    std::string meshName(size_t meshIndex) const {
        const std::string& name = model_.meshes[meshIndex].name;
        return name.empty() ? "#" + std::to_string(meshIndex) : name;
    }

    glm::dmat4 localTransform(const tinygltf::Node& node, size_t nodeIndex) const {
        const std::string where = "node " + std::to_string(nodeIndex);
        if (!node.matrix.empty()) {
            if (node.matrix.size() != 16) throw fail(where + " has a matrix without 16 numbers");
            return glm::make_mat4(node.matrix.data());  // both column-major
        }
        glm::dmat4 transform(1.0);
        if (!node.translation.empty()) {
            if (node.translation.size() != 3) throw fail(where + " has a translation without 3 numbers");
            transform = glm::translate(transform, glm::make_vec3(node.translation.data()));
        }
        if (!node.rotation.empty()) {
            if (node.rotation.size() != 4) throw fail(where + " has a rotation without 4 numbers");
            const glm::dquat rotation(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
            const double length = glm::length(rotation);
            if (!(length > 0.0)) throw fail(where + " has a zero or non-finite rotation quaternion");
            transform *= glm::mat4_cast(rotation / length);
        }
        if (!node.scale.empty()) {
            if (node.scale.size() != 3) throw fail(where + " has a scale without 3 numbers");
            transform = glm::scale(transform, glm::make_vec3(node.scale.data()));
        }
        return transform;
    }

    // Nodes carrying a mesh with their world transforms. Walks with an explicit stack
    // so a deep hierarchy cannot overflow the call stack, and visits each node once so
    // a cycle cannot loop.
    std::vector<std::pair<size_t, glm::mat4>> meshNodes() const {
        std::vector<int> roots;
        if (!model_.scenes.empty()) {
            const int sceneIndex = model_.defaultScene >= 0 ? model_.defaultScene : 0;
            if (size_t(sceneIndex) >= model_.scenes.size())
                throw fail("default scene " + std::to_string(sceneIndex) + " does not exist");
            roots = model_.scenes[size_t(sceneIndex)].nodes;
        } else {
            std::vector<bool> isChild(model_.nodes.size(), false);
            for (const tinygltf::Node& node : model_.nodes) {
                for (int child : node.children) {
                    if (child >= 0 && size_t(child) < isChild.size()) isChild[size_t(child)] = true;
                }
            }
            for (size_t i = 0; i < model_.nodes.size(); ++i) {
                if (!isChild[i]) roots.push_back(int(i));
            }
        }
        struct Pending {
            int node;
            glm::dmat4 parent;
            uint32_t depth;
        };
        std::vector<Pending> pending;
        for (auto root = roots.rbegin(); root != roots.rend(); ++root) pending.push_back({*root, glm::dmat4(1.0), 1});
        std::vector<bool> visited(model_.nodes.size(), false);
        std::vector<std::pair<size_t, glm::mat4>> found;
        while (!pending.empty()) {
            const auto [nodeIndex, parent, depth] = pending.back();
            pending.pop_back();
            if (nodeIndex < 0 || size_t(nodeIndex) >= model_.nodes.size())
                throw fail("node " + std::to_string(nodeIndex) + " does not exist");
            if (visited[size_t(nodeIndex)]) {
                throw fail("node " + std::to_string(nodeIndex) + " is reached twice; the node graph must be a tree");
            }
            visited[size_t(nodeIndex)] = true;
            const tinygltf::Node& node = model_.nodes[size_t(nodeIndex)];
            const glm::dmat4 world = parent * localTransform(node, size_t(nodeIndex));
            const double determinant = glm::determinant(glm::dmat3(world));
            if (!std::isfinite(determinant) || !std::isfinite(world[3][0] + world[3][1] + world[3][2])) {
                throw fail("node " + std::to_string(nodeIndex) + " has a non-finite transform");
            }
            // Vertices are transformed in float: a transform finite in double may not be.
            for (int column = 0; column < 4; ++column) {
                for (int row = 0; row < 4; ++row) {
                    if (!(std::abs(world[column][row]) <= double(std::numeric_limits<float>::max())))
                        throw fail("node " + std::to_string(nodeIndex) + " has a transform beyond the float range");
                }
            }
            if (node.mesh >= 0) {
                if (size_t(node.mesh) >= model_.meshes.size())
                    throw fail("node " + std::to_string(nodeIndex) + " refers to a missing mesh");
                // A node scaled to nothing (a common way to hide it) shows nothing.
                if (determinant != 0.0) found.emplace_back(size_t(nodeIndex), glm::mat4(world));
            }
            if (!node.children.empty() && depth >= limits_.maxNodeDepth) {
                throw fail("node " + std::to_string(nodeIndex) + " has children deeper than the limit of " +
                           std::to_string(limits_.maxNodeDepth) + " hierarchy levels");
            }
            for (auto child = node.children.rbegin(); child != node.children.rend(); ++child) {
                pending.push_back({*child, world, depth + 1});
            }
        }
        return found;
    }

    AccessorData accessor(int index, const std::string& role) const {
        if (index < 0 || size_t(index) >= model_.accessors.size())
            throw fail(role + " accessor " + std::to_string(index) + " does not exist");
        const tinygltf::Accessor& accessor = model_.accessors[size_t(index)];
        const std::string where = "accessor " + std::to_string(index) + " (" + role + ")";
        if (accessor.sparse.isSparse) throw fail(where + " is sparse, which is not supported");
        if (accessor.bufferView < 0 || size_t(accessor.bufferView) >= model_.bufferViews.size()) {
            throw fail(where + " has no bufferView");
        }
        const tinygltf::BufferView& view = model_.bufferViews[size_t(accessor.bufferView)];
        if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size()) throw fail(where + " uses a missing buffer");
        const std::vector<unsigned char>& data = model_.buffers[size_t(view.buffer)].data;
        if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
            throw fail("bufferView " + std::to_string(accessor.bufferView) + " extends past the end of its buffer");
        }
        const int componentSize = tinygltf::GetComponentSizeInBytes(uint32_t(accessor.componentType));
        const int components = tinygltf::GetNumComponentsInType(uint32_t(accessor.type));
        if (componentSize <= 0 || components <= 0) throw fail(where + " has an invalid component type or type");
        const size_t elementSize = size_t(componentSize) * size_t(components);
        const size_t stride = view.byteStride != 0 ? view.byteStride : elementSize;
        if (stride < elementSize) throw fail(where + " has a byteStride smaller than its elements");
        // offset + stride * (count - 1) + elementSize <= byteLength, without overflow.
        const size_t available = accessor.byteOffset <= view.byteLength ? view.byteLength - accessor.byteOffset : 0;
        if (accessor.byteOffset > view.byteLength ||
            (accessor.count > 0 && (available < elementSize || (accessor.count - 1) > (available - elementSize) / stride))) {
            throw fail(where + " with " + std::to_string(accessor.count) + " elements reads past the end of bufferView " +
                       std::to_string(accessor.bufferView));
        }
        return {data.data() + view.byteOffset + accessor.byteOffset, stride, accessor.count, accessor.componentType,
                accessor.normalized};
    }

    void expectType(int index, const std::string& role, int type, std::initializer_list<int> componentTypes) const {
        const tinygltf::Accessor& accessor = model_.accessors[size_t(index)];
        if (accessor.type != type ||
            std::find(componentTypes.begin(), componentTypes.end(), accessor.componentType) == componentTypes.end()) {
            throw fail("accessor " + std::to_string(index) + " (" + role + ") has type " + std::to_string(accessor.type) +
                       " / component type " + std::to_string(accessor.componentType) + ", not the expected ones");
        }
    }

    std::vector<glm::vec3> readVec3(int index, const std::string& role) const {
        const AccessorData data = accessor(index, role);
        expectType(index, role, TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT});
        std::vector<glm::vec3> values(data.count);
        for (size_t i = 0; i < data.count; ++i) {
            values[i] = {data.element<float>(i, 0), data.element<float>(i, 1), data.element<float>(i, 2)};
            if (!std::isfinite(values[i].x + values[i].y + values[i].z)) {
                throw fail(role + " " + std::to_string(i) + " has a non-finite (NaN or infinite) coordinate");
            }
        }
        return values;
    }

    std::vector<glm::vec2> readTexcoords(int index, const std::string& role) const {
        const AccessorData data = accessor(index, role);
        expectType(
            index, role, TINYGLTF_TYPE_VEC2,
            {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
        if (data.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !data.normalized) {
            throw fail("accessor " + std::to_string(index) + " (" + role +
                       ") has integer texture coordinates that are not normalized");
        }
        std::vector<glm::vec2> values(data.count);
        for (size_t i = 0; i < data.count; ++i) {
            for (int c = 0; c < 2; ++c) {
                switch (data.componentType) {
                    case TINYGLTF_COMPONENT_TYPE_FLOAT: values[i][c] = data.element<float>(i, size_t(c)); break;
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                        values[i][c] = data.element<uint8_t>(i, size_t(c)) / 255.0f;
                        break;
                    default: values[i][c] = data.element<uint16_t>(i, size_t(c)) / 65535.0f; break;
                }
            }
            if (!std::isfinite(values[i].x + values[i].y)) throw fail(role + " " + std::to_string(i) + " is non-finite");
        }
        return values;
    }

    std::vector<uint32_t> readIndices(int index, const std::string& role, size_t vertexCount) const {
        const AccessorData data = accessor(index, role);
        expectType(index, role, TINYGLTF_TYPE_SCALAR,
                   {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                    TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
        checkTriangleBudget(data.count, role);
        std::vector<uint32_t> values(data.count);
        for (size_t i = 0; i < data.count; ++i) {
            switch (data.componentType) {
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: values[i] = data.element<uint8_t>(i, 0); break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: values[i] = data.element<uint16_t>(i, 0); break;
                default: values[i] = data.element<uint32_t>(i, 0); break;
            }
            if (values[i] >= vertexCount) {
                throw fail(role + " " + std::to_string(i) + " is " + std::to_string(values[i]) + ", out of range for " +
                           std::to_string(vertexCount) + " vertices");
            }
        }
        return values;
    }

    void checkTriangleBudget(size_t indexCount, const std::string& role) const {
        if (indexCount % 3 != 0) throw fail(role + ": " + std::to_string(indexCount) + " indices do not form whole triangles");
        if (triangles_ + indexCount / 3 > limits_.maxTriangles) {
            throw fail("more than the limit of " + std::to_string(limits_.maxTriangles) + " triangles");
        }
    }

    void addPrimitive(const tinygltf::Primitive& primitive, size_t meshIndex, const glm::mat4& transform) {
        const std::string name = "mesh '" + meshName(meshIndex) + "'";
        const auto attribute = [&](const char* key) {
            const auto found = primitive.attributes.find(key);
            return found == primitive.attributes.end() ? -1 : found->second;
        };
        const int positionAccessor = attribute("POSITION");
        if (positionAccessor < 0) throw fail(name + " has a primitive without POSITION");
        // The count is checked against the limit before any vertex is allocated.
        const size_t vertexCount = accessor(positionAccessor, name + " POSITION").count;
        if (vertices_ + vertexCount > limits_.maxVertices) {
            throw fail("more than the limit of " + std::to_string(limits_.maxVertices) + " vertices");
        }
        Mesh mesh;
        if (primitive.indices >= 0) {
            mesh.indices = readIndices(primitive.indices, name + " index", vertexCount);
        } else {
            checkTriangleBudget(vertexCount, name + " unindexed vertices");
            mesh.indices.resize(vertexCount);
            std::iota(mesh.indices.begin(), mesh.indices.end(), 0u);
        }
        const std::vector<glm::vec3> positions = readVec3(positionAccessor, name + " POSITION");
        std::vector<glm::vec3> normals;
        if (const int normalAccessor = attribute("NORMAL"); normalAccessor >= 0) {
            normals = readVec3(normalAccessor, name + " NORMAL");
            if (normals.size() != vertexCount) throw fail(name + " has a NORMAL count that differs from its POSITION count");
        }
        std::vector<glm::vec2> texcoords;
        if (const int texcoordAccessor = attribute("TEXCOORD_0"); texcoordAccessor >= 0) {
            texcoords = readTexcoords(texcoordAccessor, name + " TEXCOORD_0");
            if (texcoords.size() != vertexCount)
                throw fail(name + " has a TEXCOORD_0 count that differs from its POSITION count");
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
            throw fail(name + " has positions beyond the float range once transformed by its node");
        if (!normalsUsable) {
            computeSmoothNormals(mesh);
            if (notedMeshes_.insert(meshIndex).second) {
                note(name + (normals.empty() ? " has no normals" : " has zero-length normals") +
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
            if (size_t(gltfMaterial) >= model_.materials.size())
                throw fail("material " + std::to_string(gltfMaterial) + " does not exist");
            return uint32_t(gltfMaterial);
        }
        if (!defaultMaterial_) {
            defaultMaterial_ = uint32_t(scene_.materials.size());
            scene_.materials.emplace_back();
        }
        return *defaultMaterial_;
    }

    Material convertMaterial(size_t index) {
        const tinygltf::PbrMetallicRoughness& pbr = model_.materials[index].pbrMetallicRoughness;
        const std::string where = "material " + std::to_string(index);
        if (pbr.baseColorFactor.size() != 4) throw fail(where + " has a baseColorFactor without 4 numbers");
        Material material;
        material.baseColorFactor = glm::vec4(glm::make_vec4(pbr.baseColorFactor.data()));
        material.metallic = float(pbr.metallicFactor);
        material.roughness = float(pbr.roughnessFactor);
        material.doubleSided = model_.materials[index].doubleSided;
        const glm::vec4 all(material.baseColorFactor + glm::vec4(material.metallic + material.roughness));
        if (!std::isfinite(all.x + all.y + all.z + all.w)) throw fail(where + " has a non-finite factor");
        material.baseColorFactor = glm::clamp(material.baseColorFactor, 0.0f, 1.0f);
        material.metallic = std::clamp(material.metallic, 0.0f, 1.0f);
        material.roughness = std::clamp(material.roughness, 0.0f, 1.0f);
        const tinygltf::TextureInfo& textureInfo = pbr.baseColorTexture;
        if (textureInfo.index < 0) return material;
        if (textureInfo.texCoord != 0) {
            note(where + " samples its base color with TEXCOORD_" + std::to_string(textureInfo.texCoord) +
                 ", which is not loaded; texture ignored");
            return material;
        }
        if (size_t(textureInfo.index) >= model_.textures.size()) throw fail(where + " refers to a missing texture");
        const tinygltf::Texture& gltfTexture = model_.textures[size_t(textureInfo.index)];
        const int image = gltfTexture.source;
        if (image < 0 || size_t(image) >= model_.images.size()) throw fail(where + " refers to a texture without an image");
        if (gltfTexture.sampler >= 0) {
            if (size_t(gltfTexture.sampler) >= model_.samplers.size()) throw fail(where + " refers to a missing sampler");
            const tinygltf::Sampler& sampler = model_.samplers[size_t(gltfTexture.sampler)];
            const std::string samplerName = "sampler " + std::to_string(gltfTexture.sampler);
            material.wrapU = wrapMode(sampler.wrapS, samplerName + " wrapS");
            material.wrapV = wrapMode(sampler.wrapT, samplerName + " wrapT");
        }
        material.baseColorTexture = texture(size_t(image));
        return material;
    }

    TextureWrap wrapMode(int gltfWrap, const std::string& where) const {
        switch (gltfWrap) {
            case TINYGLTF_TEXTURE_WRAP_REPEAT: return TextureWrap::Repeat;
            case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return TextureWrap::ClampToEdge;
            case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return TextureWrap::MirroredRepeat;
            default: throw fail(where + " is " + std::to_string(gltfWrap) + ", not a glTF wrap mode");
        }
    }

    int texture(size_t imageIndex) {
        if (textureOfImage_[imageIndex] >= 0) return textureOfImage_[imageIndex];
        const tinygltf::Image& image = model_.images[imageIndex];
        const std::string where = "image " + std::to_string(imageIndex) + (image.uri.empty() ? "" : " ('" + image.uri + "')");
        if (image.image.empty()) throw fail(where + " could not be loaded");
        const size_t bytesPerChannel = image.bits == 16 ? 2 : 1;
        const size_t texelCount = size_t(image.width) * size_t(image.height);
        if (image.component != 4 || (image.bits != 8 && image.bits != 16) ||
            image.image.size() != texelCount * 4 * bytesPerChannel) {
            throw fail(where + " decoded to an unexpected layout");
        }
        TextureRGBA8 texture{uint32_t(image.width), uint32_t(image.height), std::vector<uint8_t>(texelCount * 4)};
        for (size_t i = 0; i < texture.texels.size(); ++i) {
            // Little-endian 16-bit channels: the high byte is the 8-bit value.
            texture.texels[i] = image.image[i * bytesPerChannel + bytesPerChannel - 1];
        }
        textureOfImage_[imageIndex] = int(scene_.textures.size());
        scene_.textures.push_back(std::move(texture));
        return textureOfImage_[imageIndex];
    }

    const tinygltf::Model& model_;
    const std::string label_;
    const SceneLimits& limits_;
    const LogCallback& log_;
    Scene scene_;
    std::vector<int> textureOfImage_;
    std::optional<uint32_t> defaultMaterial_;
    std::set<size_t> notedMeshes_;
    size_t skippedPrimitives_ = 0;
    uint64_t vertices_ = 0;
    uint64_t triangles_ = 0;
};

}  // namespace

Scene loadGltf(const std::filesystem::path& file, const SceneLimits& limits, const LogCallback& log) {
    const std::string label = file.string();
    std::string extension = file.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    const bool binary = extension == ".glb";
    if (!binary && extension != ".gltf") throw Error(label + ": expected a .gltf or .glb file");
    const std::vector<unsigned char> bytes = readBoundedFile(file, maxFileBytes(limits), label);
    return loadGltfFromMemory(bytes, binary, file.has_parent_path() ? file.parent_path() : ".", label, limits, log);
}

Scene loadGltfFromMemory(std::span<const unsigned char> bytes, bool binary, const std::filesystem::path& modelFolder,
                         const std::string& label, const SceneLimits& limits, const LogCallback& log) {
    const uint64_t maxBytes = maxFileBytes(limits);
    if (bytes.size() > maxBytes) {
        throw Error(label + ": " + std::to_string(bytes.size()) + " bytes exceed the limit of " + std::to_string(maxBytes) +
                    " bytes");
    }
    const std::span<const unsigned char> jsonText = binary ? glbJsonChunk(bytes, label) : bytes;
    if (jsonText.size() > limits.maxJsonBytes) {
        throw Error(label + ": JSON of " + std::to_string(jsonText.size()) + " bytes exceeds the limit of " +
                    std::to_string(limits.maxJsonBytes) + " bytes");
    }
    checkNestingDepth(jsonText, label);
    const json document = json::parse(jsonText.begin(), jsonText.end(), nullptr, /*allow_exceptions=*/false);
    if (document.is_discarded()) throw Error(label + ": invalid JSON");
    checkReferences(document, label);

    std::error_code error;
    const std::filesystem::path folder = std::filesystem::canonical(modelFolder, error);
    if (error) throw Error(label + ": cannot resolve its folder: " + error.message());
    FolderAccess access{folder, maxBytes, {}};
    ImageBudget images{&limits};
    tinygltf::TinyGLTF loader;
    loader.SetFsCallbacks({&fileExistsInFolder, &unexpandedPath, &readFileInFolder, &refuseWrite, &access});
    loader.SetImageLoader(&loadImageWithinLimits, &images);
    tinygltf::Model model;
    std::string errors, warnings;
    const bool loaded =
        binary ? loader.LoadBinaryFromMemory(&model, &errors, &warnings, bytes.data(), unsigned(bytes.size()), folder.string())
               : loader.LoadASCIIFromString(&model, &errors, &warnings, reinterpret_cast<const char*>(bytes.data()),
                                            unsigned(bytes.size()), folder.string());
    if (!access.error.empty()) throw Error(label + ": " + access.error);
    if (!images.error.empty()) throw Error(label + ": " + images.error);
    if (!loaded) throw Error(label + ": invalid glTF: " + oneLine(errors));
    return SceneBuilder(model, label, limits, log).build();
}

}  // namespace lw
