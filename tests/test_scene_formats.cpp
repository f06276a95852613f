// The PLY, OBJ and STL readers (docs/scene.md): meshes written here in every encoding load
// back as written; normals computed for meshes without them match the analytic ones of a
// tessellated sphere and cylinder; the shared models converted from their GLB render as the
// GLB does, and vertex colours reach the albedo.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "gpu_test.hpp"
#include "lightwarp/environment_map.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/gpu_scene.hpp"
#include "lightwarp/node_graph.hpp"
#include "lightwarp/readback.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/scene.hpp"

namespace lw {
namespace {

namespace fs = std::filesystem;

// --- writers ----------------------------------------------------------------------------

enum class PlyEncoding { Ascii, LittleEndian, BigEndian };

// One mesh as a file states it: colours are 8-bit, as scanners write them.
struct WrittenMesh {
    std::vector<glm::vec3> positions, normals;  // normals empty or one per position
    std::vector<glm::u8vec3> colors;            // empty or one per position
    std::vector<uint32_t> indices;
};

template <typename T>
void writeBinary(std::ostream& out, T value, bool bigEndian) {
    auto bytes = std::bit_cast<std::array<char, sizeof(T)>>(value);
    if (bigEndian) std::reverse(bytes.begin(), bytes.end());
    out.write(bytes.data(), bytes.size());
}

void writePly(const fs::path& file, const WrittenMesh& mesh, PlyEncoding encoding) {
    std::ofstream out(file, std::ios::binary);
    const char* format = encoding == PlyEncoding::Ascii          ? "ascii"
                         : encoding == PlyEncoding::LittleEndian ? "binary_little_endian"
                                                                 : "binary_big_endian";
    out << "ply\nformat " << format << " 1.0\ncomment written by test_scene_formats\n";
    // An element before the vertices that the reader must skip, lists included.
    out << "element material 1\nproperty list uchar float coefficients\nproperty uchar flags\n";
    out << "element vertex " << mesh.positions.size() << "\nproperty float x\nproperty float y\nproperty double z\n";
    if (!mesh.normals.empty()) out << "property float nx\nproperty float ny\nproperty float nz\n";
    if (!mesh.colors.empty()) out << "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
    out << "property short confidence\n";
    out << "element face " << mesh.indices.size() / 3 << "\nproperty uchar tag\nproperty list uchar int vertex_indices\n";
    out << "end_header\n";
    const bool big = encoding == PlyEncoding::BigEndian;
    out.precision(9);
    if (encoding == PlyEncoding::Ascii) {
        out << "2 0.5 0.25 7\n";
    } else {
        writeBinary<uint8_t>(out, 2, big);
        writeBinary(out, 0.5f, big);
        writeBinary(out, 0.25f, big);
        writeBinary<uint8_t>(out, 7, big);
    }
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
        const glm::vec3 p = mesh.positions[v];
        if (encoding == PlyEncoding::Ascii) {
            out << p.x << ' ' << p.y << ' ' << double(p.z);
            if (!mesh.normals.empty()) out << ' ' << mesh.normals[v].x << ' ' << mesh.normals[v].y << ' ' << mesh.normals[v].z;
            if (!mesh.colors.empty())
                out << ' ' << int(mesh.colors[v].r) << ' ' << int(mesh.colors[v].g) << ' ' << int(mesh.colors[v].b) << " 255";
            out << " -3\n";
            continue;
        }
        writeBinary(out, p.x, big);
        writeBinary(out, p.y, big);
        writeBinary(out, double(p.z), big);
        if (!mesh.normals.empty())
            for (int axis = 0; axis < 3; ++axis) writeBinary(out, mesh.normals[v][axis], big);
        if (!mesh.colors.empty()) {
            for (int channel = 0; channel < 3; ++channel) writeBinary<uint8_t>(out, mesh.colors[v][channel], big);
            writeBinary<uint8_t>(out, 255, big);
        }
        writeBinary<int16_t>(out, -3, big);
    }
    for (size_t t = 0; t < mesh.indices.size(); t += 3) {
        if (encoding == PlyEncoding::Ascii) {
            out << "9 3 " << mesh.indices[t] << ' ' << mesh.indices[t + 1] << ' ' << mesh.indices[t + 2] << '\n';
            continue;
        }
        writeBinary<uint8_t>(out, 9, big);
        writeBinary<uint8_t>(out, 3, big);
        for (int k = 0; k < 3; ++k) writeBinary(out, int32_t(mesh.indices[t + size_t(k)]), big);
    }
}

// Colours as `v x y z r g b`, faces as v//vn when there are normals, with negative (relative)
// indices on odd faces.
void writeObj(const fs::path& file, const WrittenMesh& mesh) {
    std::ofstream out(file);
    out.precision(9);
    out << "# written by test_scene_formats\nmtllib ../outside.mtl\no mesh\ng part\ns 1\nusemtl none\n";
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
        const glm::vec3 p = mesh.positions[v];
        out << "v " << p.x << ' ' << p.y << ' ' << p.z;
        if (!mesh.colors.empty()) {
            const glm::vec3 color = glm::vec3(mesh.colors[v]) / 255.0f;
            out << ' ' << color.r << ' ' << color.g << ' ' << color.b;
        }
        out << '\n';
    }
    for (const glm::vec3& n : mesh.normals) out << "vn " << n.x << ' ' << n.y << ' ' << n.z << '\n';
    const int64_t count = int64_t(mesh.positions.size());
    for (size_t t = 0; t < mesh.indices.size(); t += 3) {
        out << 'f';
        for (size_t k = 0; k < 3; ++k) {
            const int64_t index = (t / 3) % 2 == 1 ? int64_t(mesh.indices[t + k]) - count : int64_t(mesh.indices[t + k]) + 1;
            out << ' ' << index;
            if (!mesh.normals.empty()) out << "//" << index;
        }
        out << '\n';
    }
}

void writeStl(const fs::path& file, const WrittenMesh& mesh, bool binary) {
    std::ofstream out(file, std::ios::binary);
    if (binary) {
        std::string header = "solid but binary: the size decides";
        header.resize(80, ' ');
        out << header;
        writeBinary(out, uint32_t(mesh.indices.size() / 3), false);
        for (size_t t = 0; t < mesh.indices.size(); t += 3) {
            for (int axis = 0; axis < 3; ++axis) writeBinary(out, 0.0f, false);  // facet normals are ignored
            for (size_t k = 0; k < 3; ++k)
                for (int axis = 0; axis < 3; ++axis) writeBinary(out, mesh.positions[mesh.indices[t + k]][axis], false);
            writeBinary<uint16_t>(out, 0, false);
        }
        return;
    }
    out.precision(9);
    out << "solid test\n";
    for (size_t t = 0; t < mesh.indices.size(); t += 3) {
        out << "  facet normal 0 0 0\n    outer loop\n";
        for (size_t k = 0; k < 3; ++k) {
            const glm::vec3 p = mesh.positions[mesh.indices[t + k]];
            out << "      vertex " << p.x << ' ' << p.y << ' ' << p.z << '\n';
        }
        out << "    endloop\n  endfacet\n";
    }
    out << "endsolid test\n";
}

// Every mesh of a scene as one, in world space as loaded.
WrittenMesh flatten(const Scene& scene, bool withNormals) {
    WrittenMesh mesh;
    for (const Mesh& part : scene.meshes) {
        const uint32_t base = uint32_t(mesh.positions.size());
        for (const Vertex& vertex : part.vertices) {
            mesh.positions.push_back(vertex.position);
            if (withNormals) mesh.normals.push_back(vertex.normal);
        }
        for (const uint32_t index : part.indices) mesh.indices.push_back(base + index);
    }
    return mesh;
}

// An octahedron with uneven coordinates (not exact in decimal), normals and colours.
WrittenMesh octahedron() {
    WrittenMesh mesh;
    mesh.positions = {{1.1f, 0.01f, 0.0f}, {-0.9f, 0.0f, 0.3f}, {0.0f, 1.3f, 0.0f},
                      {0.0f, -0.7f, 0.1f}, {0.1f, 0.0f, 1.7f},  {0.0f, 0.2f, -1.0f / 3.0f}};
    for (const glm::vec3& p : mesh.positions) mesh.normals.push_back(glm::normalize(p));
    mesh.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {12, 34, 56}, {200, 100, 50}, {255, 255, 255}};
    mesh.indices = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
    return mesh;
}

Scene load(const fs::path& file, const ModelOptions& options = {}) { return loadMeshFile(file, {}, {}, options); }

// --- round trips -------------------------------------------------------------------------

TEST(SceneFormats, PlyRoundTripsInEveryEncoding) {
    const fs::path dir = test::makeTempDir("lightwarp-formats");
    WrittenMesh written = octahedron();
    written.colors.clear();
    for (const PlyEncoding encoding : {PlyEncoding::Ascii, PlyEncoding::LittleEndian, PlyEncoding::BigEndian}) {
        SCOPED_TRACE(int(encoding));
        const fs::path file = dir / ("octahedron-" + std::to_string(int(encoding)) + ".ply");
        writePly(file, written, encoding);
        const Scene scene = load(file);
        ASSERT_EQ(scene.meshes.size(), 1u);
        const Mesh& mesh = scene.meshes[0];
        EXPECT_EQ(mesh.indices, written.indices);
        ASSERT_EQ(mesh.vertices.size(), written.positions.size());
        for (size_t v = 0; v < written.positions.size(); ++v) {
            EXPECT_EQ(mesh.vertices[v].position, written.positions[v]) << v;
            EXPECT_LT(glm::length(mesh.vertices[v].normal - written.normals[v]), 1e-7f) << v;
        }
        ASSERT_EQ(scene.materials.size(), 1u);
        EXPECT_EQ(scene.materials[0].baseColorFactor, Material{}.baseColorFactor) << "a glTF mesh's default material";
        EXPECT_TRUE(scene.textures.empty());
        EXPECT_EQ(scene.bounds.min, glm::vec3(-0.9f, -0.7f, -1.0f / 3.0f));
        EXPECT_EQ(scene.bounds.max, glm::vec3(1.1f, 1.3f, 1.7f));
    }
}

TEST(SceneFormats, PlyColoursGoIntoTheSharedVerticesUnlessTurnedOff) {
    const fs::path dir = test::makeTempDir("lightwarp-formats");
    const WrittenMesh written = octahedron();
    const auto colorOf = [&](uint32_t v) { return glm::u8vec4(written.colors[v], 255); };
    for (const PlyEncoding encoding : {PlyEncoding::Ascii, PlyEncoding::BigEndian}) {
        const fs::path file = dir / ("colored-" + std::to_string(int(encoding)) + ".ply");
        writePly(file, written, encoding);
        const Scene scene = load(file);
        const Mesh& mesh = scene.meshes.at(0);
        EXPECT_TRUE(scene.textures.empty());
        const Material& material = scene.materials.at(mesh.material);
        EXPECT_EQ(material.baseColorTexture, -1);
        EXPECT_EQ(material.baseColorFactor, glm::vec4(1.0f)) << "the colours alone are the albedo";
        // Indexed as the file is: no vertex unshared.
        EXPECT_EQ(mesh.indices, written.indices);
        ASSERT_EQ(mesh.vertices.size(), written.positions.size());
        for (uint32_t v = 0; v < mesh.vertices.size(); ++v) {
            EXPECT_EQ(mesh.vertices[v].position, written.positions[v]) << v;
            EXPECT_EQ(mesh.vertices[v].color, colorOf(v)) << v;
        }
        // Without normals: a vertex split at a crease keeps its colour.
        WrittenMesh bare = written;
        bare.normals.clear();
        writePly(dir / "bare.ply", bare, encoding);
        const Scene bareScene = load(dir / "bare.ply");
        const Mesh& bareMesh = bareScene.meshes.at(0);
        EXPECT_GT(bareMesh.vertices.size(), written.positions.size()) << "the octahedron's vertices are split";
        ASSERT_EQ(bareMesh.indices.size(), written.indices.size());
        for (size_t c = 0; c < bareMesh.indices.size(); ++c) {
            const Vertex& vertex = bareMesh.vertices.at(bareMesh.indices[c]);
            EXPECT_EQ(vertex.position, written.positions[written.indices[c]]) << c;
            EXPECT_EQ(vertex.color, colorOf(written.indices[c])) << c;
        }
        const Scene plain = load(file, ModelOptions{.vertexColors = false});
        EXPECT_EQ(plain.materials.at(0).baseColorFactor, Material{}.baseColorFactor);
        for (const Vertex& vertex : plain.meshes.at(0).vertices) EXPECT_EQ(vertex.color, glm::u8vec4(255));
    }
}

TEST(SceneFormats, ObjRoundTripsWithAndWithoutNormals) {
    const fs::path dir = test::makeTempDir("lightwarp-formats");
    const WrittenMesh written = octahedron();
    writeObj(dir / "octahedron.obj", written);
    std::vector<LogMessage> notes;
    const Scene scene = loadMeshFile(dir / "octahedron.obj", {}, [&](const LogMessage& note) { notes.push_back(note); });
    const Mesh& mesh = scene.meshes.at(0);
    EXPECT_EQ(mesh.indices, written.indices);
    ASSERT_EQ(mesh.vertices.size(), written.positions.size());
    for (size_t v = 0; v < written.positions.size(); ++v) {
        EXPECT_EQ(mesh.vertices[v].position, written.positions[v]) << v;
        EXPECT_LT(glm::length(mesh.vertices[v].normal - written.normals[v]), 1e-7f) << v;
        EXPECT_EQ(mesh.vertices[v].color, glm::u8vec4(written.colors[v], 255)) << v;
    }
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_NE(notes[0].text.find("mtllib is never read"), std::string::npos) << notes[0].text;

    WrittenMesh bare = written;
    bare.normals.clear();
    writeObj(dir / "bare.obj", bare);
    const Mesh computed = load(dir / "bare.obj").meshes.at(0);
    Mesh expected;
    for (const glm::vec3& p : written.positions) expected.vertices.push_back({p, glm::vec3(0.0f), glm::vec2(0.0f)});
    expected.indices = written.indices;
    computeCreaseNormals(expected);
    ASSERT_EQ(computed.indices, expected.indices);
    ASSERT_EQ(computed.vertices.size(), expected.vertices.size());
    for (size_t v = 0; v < expected.vertices.size(); ++v)
        EXPECT_EQ(computed.vertices[v].normal, expected.vertices[v].normal) << v;
}

// '#' starts a comment anywhere on a line, as exporters write them after data.
TEST(SceneFormats, ObjCommentsRunToTheEndOfTheirLine) {
    const std::string text =
        "# a comment line\nv 0 0 0 # origin\nv 1 0 0#x\nv 0 1 0\t# y\nvn 0 0 1 # up\nf 1//1 2//1 3//1 # the face\n";
    const Scene scene = loadMeshFromMemory(std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()),
                                           MeshFormat::Obj, "comments.obj");
    const Mesh& mesh = scene.meshes.at(0);
    ASSERT_EQ(mesh.vertices.size(), 3u);
    EXPECT_EQ(mesh.vertices[1].position, glm::vec3(1, 0, 0));
    EXPECT_EQ(mesh.vertices[2].normal, glm::vec3(0, 0, 1));
    EXPECT_EQ(mesh.indices, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(SceneFormats, StlWeldsFacetsByPositionInBothEncodings) {
    const fs::path dir = test::makeTempDir("lightwarp-formats");
    const WrittenMesh written = octahedron();
    for (const bool binary : {true, false}) {
        SCOPED_TRACE(binary ? "binary" : "ascii");
        const fs::path file = dir / (binary ? "binary.stl" : "ascii.stl");
        writeStl(file, written, binary);
        const Mesh mesh = load(file).meshes.at(0);
        ASSERT_EQ(mesh.indices.size(), written.indices.size());
        for (size_t c = 0; c < mesh.indices.size(); ++c)
            EXPECT_EQ(mesh.vertices.at(mesh.indices[c]).position, written.positions[written.indices[c]]) << c;
        // Welded into the octahedron's 6 positions (vertices split at creases share them).
        std::vector<glm::vec3> positions;
        for (const Vertex& vertex : mesh.vertices)
            if (std::find(positions.begin(), positions.end(), vertex.position) == positions.end())
                positions.push_back(vertex.position);
        EXPECT_EQ(positions.size(), 6u);
    }
}

// --- computed normals against analytic ones ---------------------------------------------

// The largest angle (degrees) between computed and analytic normals over every corner.
double largestNormalError(const Mesh& analytic, float creaseAngle) {
    Mesh computed = analytic;
    for (Vertex& vertex : computed.vertices) vertex.normal = glm::vec3(0.0f);
    computeCreaseNormals(computed, creaseAngle);
    EXPECT_EQ(computed.indices.size(), analytic.indices.size());
    double largest = 0.0;
    for (size_t c = 0; c < analytic.indices.size(); ++c) {
        const Vertex& expected = analytic.vertices[analytic.indices[c]];
        const Vertex& got = computed.vertices[computed.indices[c]];
        EXPECT_EQ(got.position, expected.position);
        EXPECT_NEAR(glm::length(got.normal), 1.0f, 1e-5f);
        const double cosine = std::clamp(glm::dot(glm::dvec3(got.normal), glm::dvec3(expected.normal)), -1.0, 1.0);
        largest = std::max(largest, glm::degrees(std::acos(cosine)));
    }
    return largest;
}

TEST(SceneFormats, ComputedNormalsMatchTheSphereAndTheCylinder) {
    // Sphere, 256 x 128 grid: angle weighting is exact to first order; the poles' fans of
    // skinny triangles are the worst place.
    const double sphere = largestNormalError(makeProceduralModel("sphere").meshes.at(0), kDefaultCreaseAngleDegrees);
    // Cylinder, 256 segments: radial on the side, axial on the caps (the rim is a 90-degree
    // crease, split); the side's welded seam included.
    const double cylinder = largestNormalError(makeProceduralModel("cylinder").meshes.at(0), kDefaultCreaseAngleDegrees);
    std::printf("largest normal error: sphere %.5f degrees, cylinder %.5f degrees\n", sphere, cylinder);
    EXPECT_LT(sphere, 0.05);
    EXPECT_LT(cylinder, 0.05);
    // Without a crease (180 degrees) the rim's normals lean 45 degrees between side and cap.
    EXPECT_GT(largestNormalError(makeProceduralModel("cylinder").meshes.at(0), 180.0f), 40.0);
}

// --- malformed files ----------------------------------------------------------------------

void expectLoadError(const fs::path& file, const std::string& mentions) {
    try {
        load(file);
        ADD_FAILURE() << file << " loaded";
    } catch (const Error& error) {
        const std::string message = error.what();
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
        EXPECT_EQ(message.rfind(file.string(), 0), 0u) << message;
        EXPECT_NE(message.find(mentions), std::string::npos) << message;
    }
}

TEST(SceneFormats, MalformedFilesFailInOneLineNamingTheFileAndThePlace) {
    const fs::path dir = test::makeTempDir("lightwarp-formats");
    const auto write = [&](const std::string& name, const std::string& text) {
        std::ofstream(dir / name, std::ios::binary) << text;
        return dir / name;
    };
    const std::string plyHeader =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    expectLoadError(write("index.ply", plyHeader + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), "face 0: vertex index 3 out of range");
    expectLoadError(write("garbage.ply", plyHeader + "0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n"), "vertex 1: 'zero' is not a number");
    expectLoadError(write("format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n"), "header line 2: unknown format");
    expectLoadError(write("lying.ply",
                          "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                          "property float y\nproperty float z\nend_header\n"),
                    "more than the limit");
    expectLoadError(write("nan.ply", plyHeader + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"), "vertex 1 has a non-finite position");
    expectLoadError(write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"), "line 4: vertex index 0 out of range");
    expectLoadError(write("relative.obj", "v 0 0 0\nv 1 0 0\nf 1 2 -3\n"), "line 3: vertex index -3 out of range");
    expectLoadError(write("empty.obj", "# nothing\n"), "contains no triangles");
    expectLoadError(
        write("short.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\n"),
        "line 7: a facet has 2 vertices");
    expectLoadError(write("neither.stl", std::string(90, 'x')), "not an STL file");
    expectLoadError(write("empty.stl", ""), "empty file");
}

// --- the shared models, converted at test time ---------------------------------------------

using SceneFormatsRender = test::GpuTest;

struct Rendered {
    ImageRGBA32F color, albedo;
};

// A small frame of the G-buffer and the warped lighting under delta lights (deterministic).
Rendered render(Context& context, ShaderCompiler& compiler, const Scene& scene) {
    const uint32_t width = 200, height = 150;
    GpuScene gpuScene(context, scene);
    auto environment = EnvironmentMap::proceduralSky(context, compiler, 64);
    FrameInputs inputs;
    inputs.scene = &gpuScene;
    inputs.environment = environment.get();
    inputs.camera = frameBounds(scene.bounds, Camera::Projection::Perspective, float(width) / height);
    const nlohmann::json json = {
        {"nodes",
         {{{"name", "gbuffer"}, {"type", "GBuffer"}},
          {{"name", "shape"}, {"type", "ShapeAnalysis"}},
          {{"name", "lighting"}, {"type", "WarpedLighting"}, {"params", {{"env_samples", 0}}}}}},
        {"connections",
         {"gbuffer.normal -> shape.normal", "gbuffer.depth -> shape.depth", "gbuffer.normal -> lighting.normal",
          "gbuffer.depth -> lighting.depth", "gbuffer.albedo -> lighting.albedo", "shape.curvature -> lighting.curvature"}},
        {"outputs", {"lighting.color", "gbuffer.albedo"}},
    };
    NodeGraph nodes = NodeGraph::fromJson(json, "formats graph");
    RenderGraph graph(context);
    graph.setOutputExtent({width, height});
    nodes.build(graph, context, compiler, inputs);
    graph.compile();
    graph.executeAndWait();
    const auto read = [&](const char* slot) { return readImageRGBA32F(context, graph.image(slot), graph.finalLayout(slot)); };
    return {read("lighting.color"), read("gbuffer.albedo")};
}

// Of the linear colour, over every channel of every pixel.
struct Difference {
    double largest = 0.0;
    double mean = 0.0;
    double over5Percent = 0.0;  // the fraction of pixels differing by more than 0.05 in a channel
};

Difference difference(const ImageRGBA32F& a, const ImageRGBA32F& b) {
    Difference d;
    const size_t pixels = a.texels.size() / 4;
    for (size_t p = 0; p < pixels; ++p) {
        double pixel = 0.0;
        for (size_t c = 0; c < 3; ++c) {
            const double channel = std::abs(double(a.texels[p * 4 + c]) - double(b.texels[p * 4 + c]));
            pixel = std::max(pixel, channel);
            d.mean += channel / double(3 * pixels);
        }
        d.largest = std::max(d.largest, pixel);
        d.over5Percent += pixel > 0.05 ? 1.0 / double(pixels) : 0.0;
    }
    return d;
}

TEST_F(SceneFormatsRender, SharedModelsRenderFromEveryFormatAsFromTheirGlb) {
    const fs::path models = test::sourceDir().parent_path() / "shared" / "assets" / "models";
    if (!fs::exists(models)) GTEST_SKIP() << "../shared/assets is absent: no shared models";
    const fs::path dir = test::makeTempDir("lightwarp-formats");
    // Every shared model, from binary PLY and OBJ with the GLB's normals and from ASCII PLY,
    // binary STL and ASCII STL without normals.
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(models))
        if (entry.path().extension() == ".glb" || entry.path().extension() == ".gltf")
            names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    ASSERT_FALSE(names.empty());
    for (const std::string& modelName : names) {
        const char* name = modelName.c_str();
        SCOPED_TRACE(name);
        const Scene glb = loadModel((models / name).string());
        // A mesh file carries no glTF material: the reference is the GLB's geometry under the
        // default material that the mesh readers give (venus.gltf's own is white, metallic and
        // double-sided).
        Scene neutral = glb;
        neutral.materials = {Material{}};
        neutral.textures.clear();
        for (Mesh& mesh : neutral.meshes) mesh.material = 0;
        const Rendered reference = render(context(), compiler(), neutral);
        const WrittenMesh withNormals = flatten(glb, true), bare = flatten(glb, false);
        writePly(dir / "binary.ply", withNormals, PlyEncoding::LittleEndian);
        writeObj(dir / "normals.obj", withNormals);
        writePly(dir / "bare.ply", bare, PlyEncoding::Ascii);
        writeStl(dir / "binary.stl", bare, true);
        writeStl(dir / "ascii.stl", bare, false);
        for (const char* file : {"binary.ply", "normals.obj", "bare.ply", "binary.stl", "ascii.stl"}) {
            const Scene converted = loadModel((dir / file).string());
            EXPECT_EQ(converted.bounds.min, glb.bounds.min) << file;
            EXPECT_EQ(converted.bounds.max, glb.bounds.max) << file;
            const Difference color = difference(render(context(), compiler(), converted).color, reference.color);
            std::printf("%-14s %-12s colour difference: largest %.6f, mean %.6f, %.2f %% of pixels over 0.05\n", name, file,
                        color.largest, color.mean, 100.0 * color.over5Percent);
            // With the GLB's normals the image is the GLB's but for float rounding (normals
            // renormalized twice: 0 to 1e-6 on seven models, 6.6e-5 on venus). With computed ones
            // (split at creases, angle- rather than area-weighted) pixels at creases and
            // silhouettes differ: mean 3e-5 to 3.2e-4 and 0.01 to 0.11 % of the pixels on seven
            // models; venus, whose own normals depart further from angle-weighted crease normals,
            // 2.0e-3 and 1.04 %.
            if (std::string(file) == "binary.ply" || std::string(file) == "normals.obj") {
                EXPECT_LT(color.largest, 1e-4) << file;
            } else {
                EXPECT_LT(color.mean, 3e-3) << file;
                EXPECT_LT(color.over5Percent, 0.015) << file;
            }
        }
    }
}

TEST_F(SceneFormatsRender, VertexColoursReachTheAlbedo) {
    const fs::path dir = test::makeTempDir("lightwarp-formats");
    // A sphere coloured by its position: red to the right, green up, blue to the camera.
    const Scene sphere = makeProceduralModel("sphere");
    WrittenMesh written = flatten(sphere, true);
    for (const glm::vec3& p : written.positions)
        written.colors.push_back(glm::u8vec3(glm::round(glm::clamp(0.5f + 0.5f * p, 0.0f, 1.0f) * 255.0f)));
    writePly(dir / "colored.ply", written, PlyEncoding::LittleEndian);
    const Rendered colored = render(context(), compiler(), load(dir / "colored.ply"));
    const Rendered plain = render(context(), compiler(), load(dir / "colored.ply", ModelOptions{.vertexColors = false}));
    const auto albedoAt = [](const ImageRGBA32F& image, uint32_t x, uint32_t y) {
        const float* texel = &image.texels[(size_t(y) * image.width + x) * 4];
        return glm::vec3(texel[0], texel[1], texel[2]);
    };
    const uint32_t cx = colored.albedo.width / 2, cy = colored.albedo.height / 2;
    // The centre sees the sphere's +Z pole: (0.5, 0.5, 1) in sRGB, decoded to linear.
    const glm::vec3 centre = albedoAt(colored.albedo, cx, cy);
    std::printf("albedo at the centre (%.4f, %.4f, %.4f), plain (%.4f, %.4f, %.4f)\n", centre.r, centre.g, centre.b,
                albedoAt(plain.albedo, cx, cy).r, albedoAt(plain.albedo, cx, cy).g, albedoAt(plain.albedo, cx, cy).b);
    EXPECT_NEAR(centre.r, 0.214f, 0.01f);
    EXPECT_NEAR(centre.g, 0.214f, 0.01f);
    EXPECT_NEAR(centre.b, 1.0f, 0.01f);
    // Right of the centre more red, above it more green.
    EXPECT_GT(albedoAt(colored.albedo, cx + 20, cy).r, centre.r + 0.1f);
    EXPECT_GT(albedoAt(colored.albedo, cx, cy - 20).g, centre.g + 0.1f);
    // The sRGB8 albedo holds 0.8 as code 231, which decodes to 0.7991 (the codes 231 and 232 lie
    // 7.8e-3 apart there): within 1.7e-3 per channel.
    EXPECT_LT(glm::length(albedoAt(plain.albedo, cx, cy) - glm::vec3(0.8f)), std::sqrt(3.0f) * 1.7e-3f) << "the default material";
}

}  // namespace
}  // namespace lw
