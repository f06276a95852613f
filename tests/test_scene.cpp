// Scene input: the shared asset models, glTF files written here with known geometry,
// a corpus of malformed and hostile files, the procedural models against their analytic
// surfaces, and camera framing and projection conventions.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "gpu_test.hpp"
#include "lightwarp/camera.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/scene.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr int kUnsignedByte = 5121, kUnsignedShort = 5123, kUnsignedInt = 5125, kFloat = 5126;

// atan2 stays accurate for tiny angles, where acos of a float dot product does not.
double angleDegrees(const glm::vec3& a, const glm::vec3& b) {
    const glm::dvec3 da(a), db(b);
    return glm::degrees(std::atan2(glm::length(glm::cross(da, db)), glm::dot(da, db)));
}

void writeBytes(const fs::path& path, const std::vector<uint8_t>& bytes) {
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

std::vector<uint8_t> readBytes(const fs::path& path) {
    std::ifstream stream(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>()};
}

std::string base64(const std::vector<uint8_t>& bytes) {
    static constexpr char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string text;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        const size_t count = std::min<size_t>(3, bytes.size() - i);
        const uint32_t chunk =
            uint32_t(bytes[i]) << 16 | (count > 1 ? uint32_t(bytes[i + 1]) << 8 : 0u) | (count > 2 ? uint32_t(bytes[i + 2]) : 0u);
        text += alphabet[chunk >> 18 & 63];
        text += alphabet[chunk >> 12 & 63];
        text += count > 1 ? alphabet[chunk >> 6 & 63] : '=';
        text += count > 2 ? alphabet[chunk & 63] : '=';
    }
    return text;
}

// Uncompressed (stored-deflate) RGBA8 PNG: enough to hand stb_image a real file.
std::vector<uint8_t> encodePng(uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba) {
    const auto crc32 = [](const uint8_t* data, size_t size) {
        uint32_t crc = 0xFFFFFFFFu;
        for (size_t i = 0; i < size; ++i) {
            crc ^= data[i];
            for (int k = 0; k < 8; ++k) crc = crc & 1 ? 0xEDB88320u ^ (crc >> 1) : crc >> 1;
        }
        return ~crc;
    };
    const auto bigEndian = [](std::vector<uint8_t>& out, uint32_t value) {
        for (int shift = 24; shift >= 0; shift -= 8) out.push_back(uint8_t(value >> shift));
    };
    std::vector<uint8_t> raw;
    for (uint32_t y = 0; y < height; ++y) {
        raw.push_back(0);  // filter: none
        raw.insert(raw.end(), rgba.begin() + y * width * 4, rgba.begin() + (y + 1) * width * 4);
    }
    std::vector<uint8_t> zlib{0x78, 0x01};
    for (size_t at = 0; at < raw.size(); at += 65535) {
        const uint16_t length = uint16_t(std::min<size_t>(65535, raw.size() - at));
        zlib.insert(zlib.end(), {uint8_t(at + length == raw.size()), uint8_t(length), uint8_t(length >> 8), uint8_t(~length),
                                 uint8_t(~length >> 8)});
        zlib.insert(zlib.end(), raw.begin() + at, raw.begin() + at + length);
    }
    uint32_t a = 1, b = 0;
    for (uint8_t byte : raw) a = (a + byte) % 65521, b = (b + a) % 65521;
    bigEndian(zlib, b << 16 | a);
    std::vector<uint8_t> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    const auto chunk = [&](const char* type, const std::vector<uint8_t>& data) {
        bigEndian(png, uint32_t(data.size()));
        std::vector<uint8_t> typed(type, type + 4);
        typed.insert(typed.end(), data.begin(), data.end());
        png.insert(png.end(), typed.begin(), typed.end());
        bigEndian(png, crc32(typed.data(), typed.size()));
    };
    std::vector<uint8_t> header;
    bigEndian(header, width);
    bigEndian(header, height);
    header.insert(header.end(), {8, 6, 0, 0, 0});  // 8-bit RGBA
    chunk("IHDR", header);
    chunk("IDAT", zlib);
    chunk("IEND", {});
    return png;
}

// A glTF document with one binary buffer, built up accessor by accessor.
struct GltfModel {
    json doc = {{"asset", {{"version", "2.0"}}},
                {"scene", 0},
                {"scenes", {{{"nodes", {0}}}}},
                {"nodes", {{{"mesh", 0}}}},
                {"meshes", {{{"name", "shape"}, {"primitives", json::array()}}}},
                {"bufferViews", json::array()},
                {"accessors", json::array()}};
    std::vector<uint8_t> bin;

    int addView(const void* data, size_t size) {
        bin.resize((bin.size() + 3) / 4 * 4);
        const size_t offset = bin.size();
        bin.resize(offset + size);
        std::memcpy(bin.data() + offset, data, size);
        doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}});
        return int(doc["bufferViews"].size()) - 1;
    }
    template <typename T>
    int addAccessor(const std::vector<T>& values, int componentType, const char* type, size_t components) {
        const int view = addView(values.data(), values.size() * sizeof(T));
        doc["accessors"].push_back(
            {{"bufferView", view}, {"componentType", componentType}, {"count", values.size() / components}, {"type", type}});
        return int(doc["accessors"].size()) - 1;
    }
    json& primitive(size_t index = 0) { return doc["meshes"][0]["primitives"][index]; }

    json finished(const std::optional<std::string>& uri) const {
        json out = doc;
        out["buffers"] = {{{"byteLength", bin.size()}}};
        if (uri) out["buffers"][0]["uri"] = *uri;
        return out;
    }
    void writeEmbedded(const fs::path& path) const {
        std::ofstream(path) << finished("data:application/octet-stream;base64," + base64(bin)).dump();
    }
    void writeExternal(const fs::path& path, const std::string& uri, const fs::path& binPath) const {
        std::ofstream(path) << finished(uri).dump();
        writeBytes(binPath, bin);
    }
    void writeGlb(const fs::path& path) const {
        std::string text = finished(std::nullopt).dump();
        text.resize((text.size() + 3) / 4 * 4, ' ');
        std::vector<uint8_t> payload = bin;
        payload.resize((payload.size() + 3) / 4 * 4, 0);
        std::vector<uint8_t> glb;
        const auto word = [&](uint32_t value) {
            for (int i = 0; i < 4; ++i) glb.push_back(uint8_t(value >> (8 * i)));
        };
        glb.insert(glb.end(), {'g', 'l', 'T', 'F'});
        word(2);
        word(uint32_t(12 + 8 + text.size() + 8 + payload.size()));
        word(uint32_t(text.size()));
        word(0x4E4F534Au);
        glb.insert(glb.end(), text.begin(), text.end());
        word(uint32_t(payload.size()));
        word(0x004E4942u);
        glb.insert(glb.end(), payload.begin(), payload.end());
        writeBytes(path, glb);
    }
};

std::vector<float> flatten(const std::vector<glm::vec3>& points) {
    std::vector<float> out;
    for (const glm::vec3& p : points) out.insert(out.end(), {p.x, p.y, p.z});
    return out;
}

const std::vector<glm::vec3> kOctahedronPositions{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
// Counter-clockwise seen from outside.
const std::vector<uint32_t> kOctahedronIndices{0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};

// Octahedron with its radial normals and indices of the given component type.
GltfModel octahedron(int indexComponentType = kUnsignedShort, bool withNormals = true) {
    GltfModel model;
    const int positions = model.addAccessor(flatten(kOctahedronPositions), kFloat, "VEC3", 3);
    json attributes = {{"POSITION", positions}};
    if (withNormals) attributes["NORMAL"] = model.addAccessor(flatten(kOctahedronPositions), kFloat, "VEC3", 3);
    int indices;
    if (indexComponentType == kUnsignedByte) {
        indices = model.addAccessor(std::vector<uint8_t>(kOctahedronIndices.begin(), kOctahedronIndices.end()), kUnsignedByte,
                                    "SCALAR", 1);
    } else if (indexComponentType == kUnsignedShort) {
        indices = model.addAccessor(std::vector<uint16_t>(kOctahedronIndices.begin(), kOctahedronIndices.end()), kUnsignedShort,
                                    "SCALAR", 1);
    } else {
        indices = model.addAccessor(kOctahedronIndices, kUnsignedInt, "SCALAR", 1);
    }
    model.primitive() = {{"attributes", attributes}, {"indices", indices}, {"mode", 4}};
    return model;
}

// Every triangle winds counter-clockwise around the normals of its vertices.
void expectWindingFollowsNormals(const lw::Mesh& mesh, const std::string& what) {
    size_t wrong = 0;
    for (size_t t = 0; t < mesh.indices.size(); t += 3) {
        const lw::Vertex &a = mesh.vertices[mesh.indices[t]], &b = mesh.vertices[mesh.indices[t + 1]],
                         &c = mesh.vertices[mesh.indices[t + 2]];
        const glm::vec3 face = glm::cross(b.position - a.position, c.position - a.position);
        if (glm::dot(face, a.normal + b.normal + c.normal) <= 0.0f) ++wrong;
    }
    EXPECT_EQ(wrong, 0u) << what << ": triangles winding against their normals";
}

void expectUnitNormals(const lw::Scene& scene, const std::string& what) {
    size_t bad = 0;
    for (const lw::Mesh& mesh : scene.meshes) {
        for (const lw::Vertex& vertex : mesh.vertices) {
            if (!(std::abs(glm::length(vertex.normal) - 1.0f) < 1e-4f)) ++bad;
        }
    }
    EXPECT_EQ(bad, 0u) << what << ": normals that are not unit length";
}

// --- shared assets --------------------------------------------------------------------

TEST(SceneAssets, EveryModelLoadsWithItsTriangleCount) {
    const fs::path folder = std::string(LIGHTWARP_SOURCE_DIR) + "/../shared/assets/models";
    if (!fs::is_directory(folder)) GTEST_SKIP() << "no shared assets at " << folder;
    const std::vector<std::pair<std::string, size_t>> models{
        {"bunny.glb", 69451}, {"armadillo.glb", 86482},  {"dragon.glb", 100000}, {"nefertiti.glb", 99938},
        {"teapot.glb", 6320}, {"max-planck.glb", 10540}, {"venus.gltf", 31398},  {"suzanne.gltf", 15744}};
    for (const auto& [name, triangles] : models) {
        SCOPED_TRACE(name);
        const lw::Scene scene = lw::loadGltf(folder / name);
        EXPECT_EQ(scene.triangleCount(), triangles);
        expectUnitNormals(scene, name);
        float farthest = 0.0f;
        for (const lw::Mesh& mesh : scene.meshes) {
            ASSERT_LT(mesh.material, scene.materials.size());
            for (const lw::Vertex& vertex : mesh.vertices) farthest = std::max(farthest, glm::length(vertex.position));
        }
        std::printf("%s: %zu triangles, farthest vertex %.4f from the origin, bounds center (%.3f, %.3f, %.3f)\n", name.c_str(),
                    scene.triangleCount(), farthest, scene.bounds.center().x, scene.bounds.center().y, scene.bounds.center().z);
        EXPECT_GE(scene.bounds.radius(), 0.99f * farthest - glm::length(scene.bounds.center()));
        // The README's conversion (centered, bounding radius 1) covers the GLB files; the
        // two .gltf files are kept as their source shipped them.
        if (fs::path(name).extension() == ".glb") {
            EXPECT_NEAR(farthest, 1.0f, 0.02f);
            EXPECT_LT(glm::length(scene.bounds.center()), 0.05f);
        } else {
            EXPECT_GT(farthest, 0.25f);
            EXPECT_LT(farthest, 4.0f);
        }
    }
}

// --- files written here ---------------------------------------------------------------

TEST(SceneGltf, EveryIndexTypeAndContainerGivesTheSameOctahedron) {
    const fs::path dir = lw::test::makeTempDir("lightwarp-scene");
    for (const int indexType : {kUnsignedByte, kUnsignedShort, kUnsignedInt}) {
        const GltfModel model = octahedron(indexType);
        const std::string stem = "octahedron-" + std::to_string(indexType);
        model.writeGlb(dir / (stem + ".glb"));
        model.writeEmbedded(dir / (stem + ".gltf"));
        fs::create_directories(dir / "data");
        model.writeExternal(dir / (stem + "-external.gltf"), "data/" + stem + "%20buffer.bin",
                            dir / "data" / (stem + " buffer.bin"));
        for (const std::string& file : {stem + ".glb", stem + ".gltf", stem + "-external.gltf"}) {
            SCOPED_TRACE(file);
            const lw::Scene scene = lw::loadGltf(dir / file);
            ASSERT_EQ(scene.meshes.size(), 1u);
            const lw::Mesh& mesh = scene.meshes[0];
            EXPECT_EQ(scene.triangleCount(), 8u);
            EXPECT_EQ(mesh.indices, kOctahedronIndices);
            ASSERT_EQ(mesh.vertices.size(), 6u);
            for (size_t i = 0; i < 6; ++i) {
                EXPECT_EQ(mesh.vertices[i].position, kOctahedronPositions[i]);
                EXPECT_EQ(mesh.vertices[i].normal, kOctahedronPositions[i]);
            }
            ASSERT_EQ(scene.materials.size(), 1u);  // the default one
            EXPECT_EQ(scene.bounds.min, glm::vec3(-1));
            EXPECT_EQ(scene.bounds.max, glm::vec3(1));
        }
    }
}

TEST(SceneGltf, MissingNormalsBecomeSmoothAreaWeightedNormals) {
    const fs::path dir = lw::test::makeTempDir("lightwarp-scene");
    // By symmetry the area-weighted normal at each octahedron corner is exactly radial.
    octahedron(kUnsignedShort, false).writeGlb(dir / "octahedron.glb");
    const lw::Scene octahedronScene = lw::loadGltf(dir / "octahedron.glb");
    for (const lw::Vertex& vertex : octahedronScene.meshes.at(0).vertices) {
        EXPECT_LT(glm::length(vertex.normal - vertex.position), 1e-6f);
    }

    // A sphere as an unindexed triangle soup, split into two primitives: only welding
    // equal positions makes the normals smooth, and the note is printed once per mesh.
    std::vector<glm::vec3> soup;
    const int slices = 64, stacks = 32;
    const auto point = [&](int i, int j) {
        // Exact at the seam and the poles, so coinciding points are bitwise equal.
        const double sinTheta = std::sin(std::numbers::pi * std::min(j, stacks - j) / stacks);
        const double cosTheta = std::cos(std::numbers::pi * j / stacks), phi = 2 * std::numbers::pi * (i % slices) / slices;
        return glm::vec3(glm::dvec3(sinTheta * std::cos(phi), cosTheta, sinTheta * std::sin(phi)));
    };
    for (int j = 0; j < stacks; ++j) {
        for (int i = 0; i < slices; ++i) {
            // Counter-clockwise from outside; pole triangles collapse and are left out.
            if (j > 0) soup.insert(soup.end(), {point(i, j), point(i + 1, j), point(i + 1, j + 1)});
            if (j < stacks - 1) soup.insert(soup.end(), {point(i, j), point(i + 1, j + 1), point(i, j + 1)});
        }
    }
    GltfModel model;
    const size_t half = soup.size() / 6 * 3;
    for (const auto& part : {std::vector<glm::vec3>(soup.begin(), soup.begin() + long(half)),
                             std::vector<glm::vec3>(soup.begin() + long(half), soup.end())}) {
        model.doc["meshes"][0]["primitives"].push_back(
            {{"attributes", {{"POSITION", model.addAccessor(flatten(part), kFloat, "VEC3", 3)}}}});
    }
    const fs::path file = dir / "soup.gltf";
    model.writeEmbedded(file);
    std::vector<lw::LogMessage> notes;
    testing::internal::CaptureStderr();
    const lw::Scene scene = lw::loadGltf(file, {}, [&](const lw::LogMessage& note) { notes.push_back(note); });
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "") << "the library printed";
    ASSERT_EQ(notes.size(), 1u) << "one note per mesh, not per primitive";
    EXPECT_EQ(notes[0].level, lw::LogLevel::Note);
    EXPECT_EQ(notes[0].source, file.string());
    EXPECT_EQ(notes[0].text, "mesh 'shape' has no normals; computed smooth area-weighted normals");
    ASSERT_EQ(scene.meshes.size(), 2u);
    EXPECT_EQ(scene.triangleCount(), soup.size() / 3);
    double worst = 0.0, sum = 0.0;
    size_t count = 0;
    for (const lw::Mesh& mesh : scene.meshes) {
        expectWindingFollowsNormals(mesh, "soup sphere");
        for (const lw::Vertex& vertex : mesh.vertices) {
            const double angle = angleDegrees(vertex.normal, vertex.position);
            worst = std::max(worst, angle);
            sum += angle;
            ++count;
        }
    }
    std::printf("computed normals vs radial: mean %.3f, worst %.3f degrees\n", sum / double(count), worst);
    // Unwelded, every vertex would take its own face's normal: about 2 degrees off on
    // average. Welded, only the ring next to each pole keeps a faceting bias.
    EXPECT_LT(sum / double(count), 0.5);
    EXPECT_LT(worst, 3.5);
}

TEST(SceneGltf, NodeTransformsFlattenIntoWorldSpace) {
    const uint32_t seed = lw::test::testSeed();
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 random(seed);
    std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
    const glm::vec3 translation(uniform(random), uniform(random), uniform(random));
    const glm::quat rotation = glm::normalize(glm::quat(uniform(random), uniform(random), uniform(random), uniform(random)));
    // A mirroring, non-uniform scale: normals need the inverse transpose, winding flips.
    const glm::vec3 scale(-(1.5f + uniform(random)), 0.5f + 0.25f * uniform(random), 2.0f + uniform(random));
    GltfModel model = octahedron();
    const glm::mat4 parentMatrix = glm::translate(glm::mat4(1.0f), glm::vec3(3, -1, 2)) *
                                   glm::rotate(glm::mat4(1.0f), 0.7f, glm::normalize(glm::vec3(1, 2, 3)));
    model.doc["nodes"] = {{{"children", {1}}, {"matrix", std::vector<float>(&parentMatrix[0][0], &parentMatrix[0][0] + 16)}},
                          {{"mesh", 0},
                           {"translation", {translation.x, translation.y, translation.z}},
                           {"rotation", {rotation.x, rotation.y, rotation.z, rotation.w}},
                           {"scale", {scale.x, scale.y, scale.z}}}};
    const fs::path file = lw::test::makeTempDir("lightwarp-scene") / "nodes.glb";
    model.writeGlb(file);
    const lw::Scene scene = lw::loadGltf(file);
    const glm::mat4 world = parentMatrix * glm::translate(glm::mat4(1.0f), translation) * glm::mat4_cast(rotation) *
                            glm::scale(glm::mat4(1.0f), scale);
    const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(world)));
    const lw::Mesh& mesh = scene.meshes.at(0);
    for (size_t i = 0; i < 6; ++i) {
        EXPECT_LT(glm::length(mesh.vertices[i].position - glm::vec3(world * glm::vec4(kOctahedronPositions[i], 1))), 1e-4f);
        EXPECT_LT(angleDegrees(mesh.vertices[i].normal, normalMatrix * kOctahedronPositions[i]), 1e-2);
    }
    expectWindingFollowsNormals(mesh, "mirrored octahedron");
    EXPECT_NE(mesh.indices, kOctahedronIndices);
}

TEST(SceneGltf, BaseColorTextureAndMaterialFactorsLoad) {
    const uint32_t seed = lw::test::testSeed();
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 random(seed);
    const uint32_t width = 5, height = 3;
    std::vector<uint8_t> texels(width * height * 4);
    for (uint8_t& texel : texels) texel = uint8_t(random());
    GltfModel model = octahedron();
    const std::vector<uint8_t> png = encodePng(width, height, texels);
    model.doc["images"] = {{{"bufferView", model.addView(png.data(), png.size())}, {"mimeType", "image/png"}}};
    model.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
    model.doc["samplers"] = {{{"wrapS", 33648}, {"wrapT", 33071}}};
    model.doc["materials"] = {{{"pbrMetallicRoughness",
                                {{"baseColorFactor", {0.25, 0.5, 0.75, 1.0}},
                                 {"baseColorTexture", {{"index", 0}}},
                                 {"metallicFactor", 0.125},
                                 {"roughnessFactor", 0.375}}},
                               {"doubleSided", true}},
                              nlohmann::json::object()};
    model.primitive()["material"] = 0;
    const fs::path file = lw::test::makeTempDir("lightwarp-scene") / "textured.glb";
    model.writeGlb(file);
    const lw::Scene scene = lw::loadGltf(file);
    ASSERT_EQ(scene.materials.size(), 2u);
    const lw::Material& material = scene.materials[0];
    EXPECT_TRUE(material.doubleSided);
    EXPECT_FALSE(scene.materials[1].doubleSided) << "glTF's default is single-sided";
    EXPECT_EQ(material.wrapU, lw::TextureWrap::MirroredRepeat);
    EXPECT_EQ(material.wrapV, lw::TextureWrap::ClampToEdge);
    EXPECT_EQ(scene.materials[1].wrapU, lw::TextureWrap::Repeat) << "glTF's default wrap";
    EXPECT_EQ(material.baseColorFactor, glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
    EXPECT_EQ(material.metallic, 0.125f);
    EXPECT_EQ(material.roughness, 0.375f);
    ASSERT_EQ(material.baseColorTexture, 0);
    ASSERT_EQ(scene.textures.size(), 1u);
    EXPECT_EQ(scene.textures[0].width, width);
    EXPECT_EQ(scene.textures[0].height, height);
    EXPECT_EQ(scene.textures[0].texels, texels);
}

// --- malformed and hostile files ------------------------------------------------------

void expectLoadError(const fs::path& file, const std::string& word, const lw::SceneLimits& limits = {}) {
    try {
        lw::loadGltf(file, limits);
        ADD_FAILURE() << file << " loaded; expected an error containing '" << word << "'";
    } catch (const lw::Error& error) {
        const std::string message = error.what();
        EXPECT_NE(message.find(file.filename().string()), std::string::npos) << message;
        EXPECT_NE(message.find(word), std::string::npos) << "expected '" << word << "' in: " << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
}

class SceneMalformed : public ::testing::Test {
protected:
    void SetUp() override {
        root_ = lw::test::makeTempDir("lightwarp-scene");
        dir_ = root_ / "model";
        fs::create_directories(dir_);
        // A valid buffer outside the model folder: a loader that followed the hostile
        // URIs below would load it and succeed.
        octahedron().writeExternal(root_ / "decoy.gltf", "secret.bin", root_ / "secret.bin");
        ASSERT_EQ(lw::loadGltf(root_ / "decoy.gltf").triangleCount(), 8u);
    }
    fs::path glb(const GltfModel& model, const std::string& name) const {
        model.writeGlb(dir_ / name);
        return dir_ / name;
    }
    fs::path withBufferUri(const std::string& uri, const std::string& name) const {
        std::ofstream(dir_ / name) << octahedron().finished(uri).dump();
        return dir_ / name;
    }
    fs::path root_, dir_;
};

TEST_F(SceneMalformed, BrokenGlbContainers) {
    const fs::path valid = glb(octahedron(), "valid.glb");
    const std::vector<uint8_t> bytes = readBytes(valid);
    std::vector<uint8_t> truncated(bytes.begin(), bytes.begin() + long(bytes.size() * 3 / 5));
    writeBytes(dir_ / "truncated.glb", truncated);
    expectLoadError(dir_ / "truncated.glb", "truncated");
    writeBytes(dir_ / "empty.glb", {});
    expectLoadError(dir_ / "empty.glb", "truncated");

    std::vector<uint8_t> lyingJson = bytes;
    const uint32_t huge = 0x7FFFFFF0u;
    std::memcpy(lyingJson.data() + 12, &huge, 4);
    writeBytes(dir_ / "lying-json-chunk.glb", lyingJson);
    expectLoadError(dir_ / "lying-json-chunk.glb", "chunk 0");

    uint32_t jsonLength;
    std::memcpy(&jsonLength, bytes.data() + 12, 4);
    std::vector<uint8_t> lyingBin = bytes;
    std::memcpy(lyingBin.data() + 20 + jsonLength, &huge, 4);
    writeBytes(dir_ / "lying-bin-chunk.glb", lyingBin);
    expectLoadError(dir_ / "lying-bin-chunk.glb", "chunk 1");

    const uint32_t seed = lw::test::testSeed();
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 random(seed);
    std::vector<uint8_t> garbage = bytes;
    for (uint32_t i = 0; i < jsonLength; ++i) garbage[20 + i] = uint8_t(random());
    writeBytes(dir_ / "garbage-json.glb", garbage);
    expectLoadError(dir_ / "garbage-json.glb", "JSON");

    std::vector<uint8_t> badMagic = bytes;
    badMagic[0] = 'x';
    writeBytes(dir_ / "bad-magic.glb", badMagic);
    expectLoadError(dir_ / "bad-magic.glb", "magic");
}

TEST_F(SceneMalformed, UrisStayInsideTheModelFolder) {
    expectLoadError(withBufferUri("../secret.bin", "traversal.gltf"), "leaves the model's folder");
    expectLoadError(withBufferUri("%2e%2e/secret.bin", "encoded-traversal.gltf"), "leaves the model's folder");
    expectLoadError(withBufferUri("sub/../../secret.bin", "inner-traversal.gltf"), "leaves the model's folder");
    expectLoadError(withBufferUri("/etc/passwd", "absolute.gltf"), "absolute");
    expectLoadError(withBufferUri((root_ / "secret.bin").string(), "absolute-decoy.gltf"), "absolute");
    expectLoadError(withBufferUri("http://example.com/secret.bin", "http.gltf"), "scheme 'http:'");
    expectLoadError(withBufferUri("file:///etc/passwd", "file-scheme.gltf"), "scheme 'file:'");
    fs::create_symlink(root_ / "secret.bin", dir_ / "link.bin");
    expectLoadError(withBufferUri("link.bin", "symlink.gltf"), "outside the model's folder");
    expectLoadError(withBufferUri("missing.bin", "missing-buffer.gltf"), "not found");

    GltfModel image = octahedron();
    image.doc["images"] = {{{"uri", "../secret.png"}}};
    expectLoadError(glb(image, "image-traversal.glb"), "leaves the model's folder");
}

TEST_F(SceneMalformed, AccessorsAndIndicesAreRangeChecked) {
    GltfModel indices = octahedron();
    std::vector<uint16_t> badIndices(kOctahedronIndices.begin(), kOctahedronIndices.end());
    badIndices[7] = 99;
    indices.primitive()["indices"] = indices.addAccessor(badIndices, kUnsignedShort, "SCALAR", 1);
    expectLoadError(glb(indices, "index-out-of-range.glb"), "out of range");

    GltfModel pastView = octahedron();
    pastView.doc["accessors"][0]["count"] = 7;
    expectLoadError(glb(pastView, "accessor-past-view.glb"), "past the end of bufferView");

    GltfModel offset = octahedron();
    offset.doc["accessors"][0]["byteOffset"] = 8;
    expectLoadError(glb(offset, "accessor-offset-past-view.glb"), "past the end of bufferView");

    GltfModel hugeCount = octahedron();
    hugeCount.doc["accessors"][2]["count"] = uint64_t(1) << 31;
    expectLoadError(glb(hugeCount, "huge-index-count.glb"), "past the end of bufferView");
    hugeCount.doc["accessors"][2]["count"] = uint64_t(1) << 62;
    expectLoadError(glb(hugeCount, "enormous-index-count.glb"), "past the end of bufferView");

    GltfModel stride = octahedron();
    stride.doc["bufferViews"][0]["byteStride"] = 252;  // the largest glTF allows
    expectLoadError(glb(stride, "huge-stride.glb"), "past the end of bufferView");

    GltfModel pastBuffer = octahedron();
    pastBuffer.doc["bufferViews"][1]["byteLength"] = 1 << 20;
    expectLoadError(glb(pastBuffer, "view-past-buffer.glb"), "past the end of buffer 0");

    GltfModel wrongType = octahedron();
    wrongType.doc["accessors"][0]["componentType"] = kUnsignedShort;
    expectLoadError(glb(wrongType, "position-not-float.glb"), "expected");

    GltfModel partial = octahedron();
    partial.doc["accessors"][2]["count"] = 23;
    expectLoadError(glb(partial, "partial-triangle.glb"), "whole triangles");

    GltfModel noPosition = octahedron();
    noPosition.primitive()["attributes"].erase("POSITION");
    expectLoadError(glb(noPosition, "no-position.glb"), "POSITION");

    GltfModel missingAccessor = octahedron();
    missingAccessor.primitive()["attributes"]["NORMAL"] = 42;
    expectLoadError(glb(missingAccessor, "missing-accessor.glb"), "42");
}

TEST_F(SceneMalformed, NonFinitePositionsAreRejected) {
    for (const float bad : {std::nanf(""), std::numeric_limits<float>::infinity()}) {
        std::vector<glm::vec3> positions = kOctahedronPositions;
        positions[3].y = bad;
        GltfModel model = octahedron();
        model.primitive()["attributes"]["POSITION"] = model.addAccessor(flatten(positions), kFloat, "VEC3", 3);
        expectLoadError(glb(model, std::isnan(bad) ? "nan.glb" : "inf.glb"), "non-finite");
    }
}

TEST_F(SceneMalformed, StructuralAttacksAndLimits) {
    GltfModel cycle = octahedron();
    cycle.doc["nodes"] = {{{"mesh", 0}, {"children", {1}}}, {{"children", {0}}}};
    expectLoadError(glb(cycle, "node-cycle.glb"), "reached twice");

    GltfModel deep = octahedron();
    std::string nested =
        "{\"asset\":{\"version\":\"2.0\",\"extras\":" + std::string(100000, '[') + std::string(100000, ']') + "}}";
    std::ofstream(dir_ / "deep.gltf") << nested;
    expectLoadError(dir_ / "deep.gltf", "nesting");

    const fs::path valid = glb(octahedron(), "limits.glb");
    lw::SceneLimits limits;
    limits.maxVertices = 5;
    expectLoadError(valid, "limit of 5 vertices", limits);
    limits = {};
    limits.maxTriangles = 7;
    expectLoadError(valid, "limit of 7 triangles", limits);
    limits = {};
    limits.maxFileBytes = 100;
    expectLoadError(valid, "exceeds the limit", limits);

    // Only the header is real: the check must come before stb_image tries to decode.
    std::vector<uint8_t> hugePng = encodePng(1, 1, {1, 2, 3, 4});
    hugePng[16] = hugePng[20] = 0x01;  // 16.7M x 16.7M
    GltfModel hugeImage = octahedron();
    hugeImage.doc["images"] = {{{"bufferView", hugeImage.addView(hugePng.data(), hugePng.size())}, {"mimeType", "image/png"}}};
    expectLoadError(glb(hugeImage, "huge-image.glb"), "texture dimension limit");

    GltfModel notImage = octahedron();
    const std::vector<uint8_t> text{'h', 'e', 'l', 'l', 'o'};
    notImage.doc["images"] = {{{"bufferView", notImage.addView(text.data(), text.size())}, {"mimeType", "image/png"}}};
    expectLoadError(glb(notImage, "not-an-image.glb"), "neither a PNG nor a JPEG");

    for (const auto& [sampler, word] : {std::pair{nlohmann::json{{"wrapS", 12345}}, "wrapS is 12345"},
                                        std::pair{nlohmann::json{{"wrapT", -1}}, "wrapT is -1"}}) {
        GltfModel badWrap = octahedron();
        const std::vector<uint8_t> png = encodePng(1, 1, {1, 2, 3, 4});
        badWrap.doc["images"] = {{{"bufferView", badWrap.addView(png.data(), png.size())}, {"mimeType", "image/png"}}};
        badWrap.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
        // json::array: clang reads {sampler} as a copy of the object, gcc as an array.
        badWrap.doc["samplers"] = json::array({sampler});
        badWrap.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
        badWrap.primitive()["material"] = 0;
        expectLoadError(glb(badWrap, "bad-wrap.glb"), word);
    }

    GltfModel imageView = octahedron();
    imageView.doc["images"] = {{{"bufferView", 17}, {"mimeType", "image/png"}}};
    expectLoadError(glb(imageView, "image-view-missing.glb"), "missing bufferView");

    expectLoadError(dir_ / "does-not-exist.glb", "cannot open");
    std::ofstream(dir_ / "model.obj") << "v 0 0 0\n";
    expectLoadError(dir_ / "model.obj", "expected a .gltf or .glb");
}

// docs/limits.md: the deepest node hierarchy and the largest JSON.
TEST_F(SceneMalformed, HierarchyDepthAndJsonSizeLimits) {
    const auto chain = [&](uint32_t depth, const std::string& name) {
        GltfModel model = octahedron();
        model.doc["nodes"] = json::array();
        for (uint32_t i = 0; i < depth; ++i) {
            json node = {{"translation", {0.0, 0.0, 0.001}}};
            if (i + 1 < depth)
                node["children"] = {i + 1};
            else
                node["mesh"] = 0;
            model.doc["nodes"].push_back(node);
        }
        return glb(model, name);
    };
    lw::SceneLimits limits;
    limits.maxNodeDepth = 8;
    EXPECT_EQ(lw::loadGltf(chain(8, "depth-8.glb"), limits).triangleCount(), 8u);
    expectLoadError(chain(9, "depth-9.glb"), "node 7 has children deeper than the limit of 8 hierarchy levels", limits);
    EXPECT_EQ(lw::loadGltf(chain(1024, "depth-1024.glb")).triangleCount(), 8u) << "the default limit";
    expectLoadError(chain(1025, "depth-1025.glb"), "limit of 1024 hierarchy levels");

    const fs::path file = glb(octahedron(), "json-limit.glb");
    uint32_t jsonLength;
    std::memcpy(&jsonLength, readBytes(file).data() + 12, 4);
    limits = {};
    limits.maxJsonBytes = jsonLength;
    EXPECT_EQ(lw::loadGltf(file, limits).triangleCount(), 8u);
    limits.maxJsonBytes = jsonLength - 1;
    expectLoadError(file, "JSON of " + std::to_string(jsonLength) + " bytes exceeds the limit", limits);
}

// Random corruption of a valid file must end in a model or an lw::Error, never a crash.
TEST_F(SceneMalformed, RandomCorruptionNeverCrashes) {
    const uint32_t seed = lw::test::testSeed();
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 random(seed);
    GltfModel model = octahedron();
    model.doc["accessors"].push_back(model.doc["accessors"][0]);
    model.primitive()["attributes"]["TEXCOORD_0"] = model.addAccessor(std::vector<float>(12, 0.5f), kFloat, "VEC2", 2);
    const std::vector<uint8_t> bytes = readBytes(glb(model, "fuzz-source.glb"));
    uint32_t jsonLength;
    std::memcpy(&jsonLength, bytes.data() + 12, 4);
    const size_t binStart = 20 + jsonLength + 8;
    int loaded = 0, rejected = 0;
    for (int round = 0; round < 400; ++round) {
        std::vector<uint8_t> mutated = bytes;
        // Half the rounds corrupt only the binary chunk, which the JSON checks cannot see.
        const size_t from = round % 2 == 0 ? 0 : binStart;
        const int flips = 1 + int(random() % 8);
        for (int i = 0; i < flips; ++i) mutated[from + random() % (mutated.size() - from)] = uint8_t(random());
        if (random() % 4 == 0) mutated.resize(random() % mutated.size());
        writeBytes(dir_ / "fuzz.glb", mutated);
        try {
            lw::loadGltf(dir_ / "fuzz.glb");
            ++loaded;
        } catch (const lw::Error&) {
            ++rejected;
        }
    }
    EXPECT_EQ(loaded + rejected, 400);
    std::printf("corrupted files: %d loaded, %d rejected\n", loaded, rejected);
}

// --- procedural models ----------------------------------------------------------------

TEST(SceneProcedural, NamesDispatchAndUnknownNamesListTheValidOnes) {
    const std::vector<std::string> names = lw::proceduralModelNames();
    for (const char* expected : {"default", "sphere", "bumpy", "torus", "cylinder", "bowl"}) {
        EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
        EXPECT_TRUE(lw::isProceduralModel(expected));
    }
    EXPECT_FALSE(lw::isProceduralModel("teapot"));
    try {
        lw::makeProceduralModel("teapot");
        ADD_FAILURE() << "unknown name accepted";
    } catch (const lw::Error& error) {
        EXPECT_NE(std::string(error.what()).find("teapot"), std::string::npos);
        EXPECT_NE(std::string(error.what()).find("bumpy"), std::string::npos);
    }
    EXPECT_EQ(lw::loadModel("torus").triangleCount(), lw::makeProceduralModel("torus").triangleCount());
    try {
        lw::loadModel("shape.obj");
        ADD_FAILURE() << "shape.obj accepted";
    } catch (const lw::Error& error) {
        EXPECT_NE(std::string(error.what()).find("shape.obj"), std::string::npos);
    }
}

TEST(SceneProcedural, EveryModelHasUnitNormalsAndOutwardWinding) {
    for (const std::string& name : lw::proceduralModelNames()) {
        SCOPED_TRACE(name);
        const lw::Scene scene = lw::makeProceduralModel(name);
        EXPECT_GT(scene.triangleCount(), 1000u);
        expectUnitNormals(scene, name);
        for (const lw::Mesh& mesh : scene.meshes) {
            EXPECT_LT(mesh.material, scene.materials.size());
            expectWindingFollowsNormals(mesh, name);
        }
        EXPECT_GE(scene.bounds.radius(), 1.0f);
        EXPECT_LE(scene.bounds.radius(), 2.5f);
    }
}

TEST(SceneProcedural, SurfacesMatchTheirDefinitions) {
    const auto everyVertex = [](const std::string& name, const std::function<void(const lw::Vertex&)>& check) {
        SCOPED_TRACE(name);
        for (const lw::Mesh& mesh : lw::makeProceduralModel(name).meshes) {
            for (const lw::Vertex& vertex : mesh.vertices) check(vertex);
        }
    };
    everyVertex("sphere", [](const lw::Vertex& v) {
        EXPECT_NEAR(glm::length(v.position), 1.0f, 1e-6f);
        EXPECT_LT(glm::length(v.normal - v.position), 1e-6f);
    });
    everyVertex("bowl", [](const lw::Vertex& v) {
        EXPECT_NEAR(glm::length(v.position), 1.0f, 1e-6f);
        EXPECT_LE(v.position.z, 1e-6f);
        EXPECT_LT(glm::length(v.normal + v.position), 1e-6f);
    });
    everyVertex("torus", [](const lw::Vertex& v) {
        const glm::vec3 ringPoint = glm::normalize(glm::vec3(v.position.x, 0.0f, v.position.z));
        EXPECT_NEAR(glm::length(v.position - ringPoint), 0.4f, 1e-5f);
        EXPECT_LT(glm::length(v.normal - (v.position - ringPoint) / 0.4f), 1e-4f);
    });
    everyVertex("cylinder", [](const lw::Vertex& v) {
        if (std::abs(v.normal.y) == 1.0f) {  // caps
            EXPECT_EQ(v.position.y, 2.0f * v.normal.y);
            EXPECT_LE(glm::length(glm::vec2(v.position.x, v.position.z)), 1.0f + 1e-6f);
        } else {
            EXPECT_LE(std::abs(v.position.y), 2.0f);
            EXPECT_NEAR(glm::length(glm::vec2(v.position.x, v.position.z)), 1.0f, 1e-6f);
            EXPECT_LT(glm::length(v.normal - glm::vec3(v.position.x, 0.0f, v.position.z)), 1e-6f);
        }
    });
}

// The analytic normals agree with the normals of the tessellated surface itself.
TEST(SceneProcedural, AnalyticNormalsMatchTheTessellation) {
    for (const std::string& name : {std::string("sphere"), std::string("bumpy"), std::string("torus"), std::string("bowl")}) {
        SCOPED_TRACE(name);
        lw::Mesh mesh = lw::makeProceduralModel(name).meshes.at(0);
        const std::vector<lw::Vertex> analytic = mesh.vertices;
        lw::computeSmoothNormals(mesh);
        double worst = 0.0, sum = 0.0;
        for (size_t i = 0; i < analytic.size(); ++i) {
            const double angle = angleDegrees(analytic[i].normal, mesh.vertices[i].normal);
            worst = std::max(worst, angle);
            sum += angle;
        }
        std::printf("%s: analytic vs tessellated normals: mean %.3f, worst %.3f degrees\n", name.c_str(),
                    sum / double(analytic.size()), worst);
        EXPECT_LT(sum / double(analytic.size()), 0.5);
        EXPECT_LT(worst, name == "bumpy" ? 2.5 : 1.0);
    }
    const lw::Scene bumpy = lw::makeProceduralModel("bumpy");
    float lowest = 2.0f, highest = 0.0f;
    for (const lw::Vertex& v : bumpy.meshes[0].vertices) {
        lowest = std::min(lowest, glm::length(v.position));
        highest = std::max(highest, glm::length(v.position));
    }
    // Bumps of amplitude 0.06 + 0.015 around the unit sphere, clearly present.
    EXPECT_GT(highest, 1.03f);
    EXPECT_LT(highest, 1.076f);
    EXPECT_LT(lowest, 0.97f);
    EXPECT_GT(lowest, 0.924f);
}

// --- camera ---------------------------------------------------------------------------

glm::vec3 toNdc(const glm::mat4& viewProjection, const glm::vec3& point) {
    const glm::vec4 clip = viewProjection * glm::vec4(point, 1.0f);
    return glm::vec3(clip) / clip.w;
}

TEST(Camera, FramingKeepsTheWholeBoundingSphereInView) {
    const uint32_t seed = lw::test::testSeed();
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 random(seed);
    std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
    for (int round = 0; round < 50; ++round) {
        lw::Bounds bounds;
        const glm::vec3 center(5.0f * uniform(random), 5.0f * uniform(random), 5.0f * uniform(random));
        const glm::vec3 half(0.1f + std::abs(uniform(random)), 0.1f + std::abs(uniform(random)),
                             0.1f + std::abs(uniform(random)));
        bounds.min = center - half;
        bounds.max = center + half;
        for (const auto projection : {lw::Camera::Projection::Perspective, lw::Camera::Projection::Orthographic}) {
            for (const float aspect : {0.5f, 1.0f, 16.0f / 9.0f}) {
                const lw::Camera camera = lw::frameBounds(bounds, projection, aspect);
                EXPECT_GT(camera.eye.z, center.z);
                const glm::mat4 viewProjection = camera.projectionMatrix(aspect) * camera.view();
                for (int corner = 0; corner < 8; ++corner) {
                    const glm::vec3 point(corner & 1 ? bounds.max.x : bounds.min.x, corner & 2 ? bounds.max.y : bounds.min.y,
                                          corner & 4 ? bounds.max.z : bounds.min.z);
                    const glm::vec3 ndc = toNdc(viewProjection, point);
                    EXPECT_LE(std::abs(ndc.x), 1.0f);
                    EXPECT_LE(std::abs(ndc.y), 1.0f);
                    EXPECT_GT(ndc.z, 0.0f);
                    EXPECT_LT(ndc.z, 1.0f);
                }
                // The bounding sphere fits, and fills most of the narrower side.
                float largest = 0.0f;
                for (int i = 0; i < 64; ++i) {
                    const float z = uniform(random), azimuth = 3.14159265f * uniform(random), ring = std::sqrt(1.0f - z * z);
                    const glm::vec3 onSphere =
                        bounds.center() + bounds.radius() * glm::vec3(ring * std::cos(azimuth), ring * std::sin(azimuth), z);
                    const glm::vec3 ndc = toNdc(viewProjection, onSphere);
                    EXPECT_LE(std::abs(ndc.x), 1.0f);
                    EXPECT_LE(std::abs(ndc.y), 1.0f);
                    EXPECT_GT(ndc.z, 0.0f);
                    EXPECT_LT(ndc.z, 1.0f);
                }
                for (const glm::vec3 edge : {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)}) {
                    const glm::vec3 ndc = toNdc(viewProjection, bounds.center() + bounds.radius() * edge);
                    largest = std::max({largest, std::abs(ndc.x), std::abs(ndc.y)});
                }
                EXPECT_GT(largest, 0.8f);
            }
        }
    }
}

TEST(Camera, VulkanConventions) {
    for (const auto projection : {lw::Camera::Projection::Perspective, lw::Camera::Projection::Orthographic}) {
        lw::Camera camera;
        camera.projection = projection;
        camera.eye = {0, 0, 5};
        camera.target = {0, 0, 0};
        camera.nearPlane = 1.0f;
        camera.farPlane = 9.0f;
        // Right-handed view space: the target is straight ahead on -Z.
        EXPECT_LT(glm::length(glm::vec3(camera.view() * glm::vec4(0, 0, 0, 1)) - glm::vec3(0, 0, -5)), 1e-6f);
        const glm::mat4 projectionMatrix = camera.projectionMatrix(1.5f);
        // View-space +y lands at the top of the image: negative NDC y in Vulkan.
        EXPECT_LT(toNdc(projectionMatrix, {0.0f, 0.5f, -4.0f}).y, 0.0f);
        EXPECT_GT(toNdc(projectionMatrix, {0.0f, -0.5f, -4.0f}).y, 0.0f);
        EXPECT_GT(toNdc(projectionMatrix, {0.5f, 0.0f, -4.0f}).x, 0.0f);
        EXPECT_NEAR(toNdc(projectionMatrix, {0.0f, 0.0f, -1.0f}).z, 0.0f, 1e-6f);
        EXPECT_NEAR(toNdc(projectionMatrix, {0.0f, 0.0f, -9.0f}).z, 1.0f, 1e-6f);
    }
    lw::Camera camera;
    camera.fovYDegrees = 90.0f;
    camera.nearPlane = 1.0f;
    // tan(45 degrees) = 1: a point at height 2, depth 2 is on the top edge.
    EXPECT_NEAR(toNdc(camera.projectionMatrix(1.0f), {0.0f, 2.0f, -2.0f}).y, -1.0f, 1e-5f);
    camera.projection = lw::Camera::Projection::Orthographic;
    camera.orthoHeight = 4.0f;
    EXPECT_NEAR(toNdc(camera.projectionMatrix(2.0f), {4.0f, 2.0f, -3.0f}).x, 1.0f, 1e-6f);
    EXPECT_NEAR(toNdc(camera.projectionMatrix(2.0f), {4.0f, 2.0f, -3.0f}).y, -1.0f, 1e-6f);
}

// A +Z-up model turned to +Y up: every position (x, y, z) -> (x, z, -y) exactly, every normal
// with it, the same triangles wound the same way (each face still turns toward its normals),
// and the bounds of the turned vertices.
TEST(SceneTransform, TurningZUpToYUpRotatesAboutXAndKeepsTheWinding) {
    lw::Scene scene = lw::makeProceduralModel("torus");
    const lw::Scene original = scene;
    lw::turnZUpToYUp(scene);
    ASSERT_EQ(scene.meshes.size(), original.meshes.size());
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
        const lw::Mesh &turned = scene.meshes[m], &before = original.meshes[m];
        ASSERT_EQ(turned.indices, before.indices);
        for (size_t v = 0; v < turned.vertices.size(); ++v) {
            const glm::vec3 p = before.vertices[v].position, n = before.vertices[v].normal;
            EXPECT_EQ(turned.vertices[v].position, glm::vec3(p.x, p.z, -p.y)) << v;
            EXPECT_LT(glm::length(turned.vertices[v].normal - glm::vec3(n.x, n.z, -n.y)), 1e-6f) << v;
        }
        size_t agreeing = 0;
        for (size_t t = 0; t + 2 < turned.indices.size(); t += 3) {
            const lw::Vertex &a = turned.vertices[turned.indices[t]], &b = turned.vertices[turned.indices[t + 1]],
                             &c = turned.vertices[turned.indices[t + 2]];
            const glm::vec3 face = glm::cross(b.position - a.position, c.position - a.position);
            agreeing += glm::dot(face, a.normal + b.normal + c.normal) > 0.0f;
        }
        EXPECT_EQ(agreeing, turned.indices.size() / 3);
    }
    const lw::Bounds expected = lw::computeBounds(scene.meshes);
    EXPECT_EQ(scene.bounds.min, expected.min);
    EXPECT_EQ(scene.bounds.max, expected.max);
    EXPECT_EQ(scene.bounds.min, glm::vec3(original.bounds.min.x, original.bounds.min.z, -original.bounds.max.y));
}

TEST(Camera, OverridesAndVectorParsing) {
    lw::Bounds bounds{glm::vec3(-1), glm::vec3(1)};
    lw::Camera camera = lw::frameBounds(bounds, lw::Camera::Projection::Perspective, 1.0f);
    const float depthBehindTarget = camera.farPlane - glm::length(camera.eye - camera.target);
    lw::applyOverrides(camera, {.eye = glm::vec3(0, 0, 20), .fovYDegrees = 25.0f});
    EXPECT_EQ(camera.eye, glm::vec3(0, 0, 20));
    EXPECT_EQ(camera.target, glm::vec3(0));
    EXPECT_EQ(camera.fovYDegrees, 25.0f);
    EXPECT_NEAR(camera.farPlane - 20.0f, depthBehindTarget, 1e-4f);
    EXPECT_GT(camera.nearPlane, 0.0f);
    EXPECT_LT(camera.nearPlane, 20.0f - std::sqrt(3.0f));

    EXPECT_EQ(lw::parseVec3("1,2.5,-3", "--eye"), glm::vec3(1.0f, 2.5f, -3.0f));
    EXPECT_EQ(lw::parseVec3(" 0 , -1e-1 ,4 ", "--eye"), glm::vec3(0.0f, -0.1f, 4.0f));
    for (const char* bad : {"1,2", "1,2,3,4", "a,b,c", "1;2;3", "", "nan,0,0", "1,,3", "1,2,3x"}) {
        try {
            lw::parseVec3(bad, "--target");
            ADD_FAILURE() << "'" << bad << "' parsed";
        } catch (const lw::Error& error) {
            EXPECT_NE(std::string(error.what()).find("--target"), std::string::npos) << error.what();
        }
    }
}

}  // namespace
