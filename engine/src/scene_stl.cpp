// STL, binary or ASCII: facets welded by exact position into an indexed mesh, so that
// normals can be shared (the facet normals of the file are ignored). A binary file may
// start with "solid" as an ASCII one does: a file whose size is exactly what its facet
// count needs is binary.
#include <algorithm>
#include <array>
#include <cstring>
#include <unordered_map>

#include "scene_mesh_files.hpp"

namespace lw::meshfile {

namespace {

constexpr size_t kHeaderBytes = 80 + 4, kFacetBytes = 50;

struct PositionHash {
    size_t operator()(const glm::vec3& p) const {
        std::array<uint32_t, 3> bits;
        std::memcpy(bits.data(), &p, sizeof bits);
        return size_t(bits[0]) * 73856093u ^ size_t(bits[1]) * 19349663u ^ size_t(bits[2]) * 83492791u;
    }
};

// Collects triangles, giving bitwise-equal positions (-0 as +0) one vertex.
class Welder {
public:
    explicit Welder(const Context& context) : context_(context) {}

    // `where` names the facet, for the error.
    template <typename Where>
    void add(const glm::vec3& position, const Where& where) {
        if (!isFinite(position)) throw context_.fail(where() + " has a non-finite vertex");
        const glm::vec3 key = position + glm::vec3(0.0f);
        const auto [found, added] = vertexOf_.try_emplace(key, uint32_t(mesh_.positions.size()));
        if (added) {
            context_.checkVertices(mesh_.positions.size() + 1);
            mesh_.positions.push_back(key);
        }
        mesh_.indices.push_back(found->second);
    }
    void reserve(size_t triangles) { mesh_.indices.reserve(3 * triangles); }
    MeshData take() { return std::move(mesh_); }

private:
    const Context& context_;
    MeshData mesh_;
    std::unordered_map<glm::vec3, uint32_t, PositionHash> vertexOf_;
};

MeshData readBinary(std::span<const unsigned char> bytes, uint32_t facets, const Context& context) {
    context.checkTriangles(facets);
    Welder welder(context);
    welder.reserve(facets);
    for (uint32_t f = 0; f < facets; ++f) {
        const unsigned char* facet = bytes.data() + kHeaderBytes + size_t(f) * kFacetBytes;
        for (int corner = 0; corner < 3; ++corner) {
            float xyz[3];
            for (int axis = 0; axis < 3; ++axis) {
                uint32_t bits = 0;
                for (int b = 3; b >= 0; --b) bits = bits << 8 | facet[12 + 12 * corner + 4 * axis + b];
                std::memcpy(&xyz[axis], &bits, sizeof bits);
            }
            welder.add({xyz[0], xyz[1], xyz[2]}, [f] { return "facet " + std::to_string(f); });
        }
    }
    return welder.take();
}

class AsciiReader {
public:
    AsciiReader(std::span<const unsigned char> bytes, const Context& context)
        : scanner_(bytes), welder_(context), context_(context) {}

    MeshData read() {
        bool inFacet = false;
        size_t facetVertices = 0;  // of the open facet
        for (std::string_view keyword = scanner_.token(); !keyword.empty(); keyword = scanner_.token()) {
            if (keyword == "solid" || keyword == "endsolid") {
                if (inFacet) throw fail(quoted(keyword) + " inside a facet");
                scanner_.nextLine();  // the rest of the line is the solid's name
            } else if (keyword == "facet") {
                if (inFacet) throw fail("a facet starts inside another");
                expect("normal");
                for (int axis = 0; axis < 3; ++axis) readNumber();
                inFacet = true;
                facetVertices = 0;
            } else if (keyword == "outer") {
                expect("loop");
            } else if (keyword == "vertex") {
                if (!inFacet) throw fail("a vertex outside a facet");
                if (++facetVertices > 3) throw fail("a facet has more than 3 vertices");
                glm::vec3 position;
                for (int axis = 0; axis < 3; ++axis) position[axis] = readNumber();
                if (facetVertices == 1) context_.checkTriangles(++triangles_);
                welder_.add(position, [this] { return "the facet at line " + std::to_string(scanner_.line()); });
            } else if (keyword == "endloop") {
            } else if (keyword == "endfacet") {
                if (!inFacet || facetVertices != 3)
                    throw fail("a facet has " + std::to_string(facetVertices) + " vertices, not 3");
                inFacet = false;
            } else {
                throw fail("unexpected " + quoted(keyword));
            }
        }
        if (inFacet) throw fail("the file ends inside a facet");
        return welder_.take();
    }

private:
    Error fail(const std::string& what) const { return context_.fail("line " + std::to_string(scanner_.line()) + ": " + what); }

    void expect(std::string_view word) {
        const std::string_view token = scanner_.token();
        if (token != word) throw fail("expected '" + std::string(word) + "', found " + quoted(token));
    }

    float readNumber() {
        const std::string_view token = scanner_.token();
        float value = 0.0f;
        if (token.empty()) throw fail("the file ends inside a facet");
        if (!parseNumber(token, value)) throw fail(quoted(token) + " is not a number");
        return value;
    }

    TextScanner scanner_;
    Welder welder_;
    const Context& context_;
    uint64_t triangles_ = 0;
};

}  // namespace

MeshData readStl(std::span<const unsigned char> bytes, const Context& context) {
    if (bytes.size() >= kHeaderBytes) {
        const uint32_t facets =
            uint32_t(bytes[80]) | uint32_t(bytes[81]) << 8 | uint32_t(bytes[82]) << 16 | uint32_t(bytes[83]) << 24;
        if (bytes.size() == kHeaderBytes + uint64_t(facets) * kFacetBytes) return readBinary(bytes, facets, context);
    }
    const std::string_view start(reinterpret_cast<const char*>(bytes.data()), std::min<size_t>(bytes.size(), 5));
    const std::string binaryMismatch = "binary (" + std::to_string(bytes.size()) + " bytes, not 84 + 50 per facet of its count)";
    if (start != "solid") throw context.fail("not an STL file: neither ASCII (starting 'solid') nor " + binaryMismatch);
    MeshData mesh = AsciiReader(bytes, context).read();
    // A binary file whose header starts with "solid" and whose size is off reads as text
    // without a facet.
    if (mesh.indices.empty()) throw context.fail("no facets: neither ASCII facets nor " + binaryMismatch);
    return mesh;
}

}  // namespace lw::meshfile
