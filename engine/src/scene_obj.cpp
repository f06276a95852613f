// Wavefront OBJ: v (with optional r g b after x y z), vt, vn and f (v, v/vt, v//vn,
// v/vt/vn; negative indices count back from the latest), polygons fan-triangulated.
// Groups, objects, smoothing groups and materials are tolerated and ignored; mtllib is
// ignored too, so nothing but the file itself is read.
#include <array>
#include <map>
#include <unordered_map>

#include "scene_mesh_files.hpp"

namespace lw::meshfile {

namespace {

// A face corner's position, texture coordinate and normal indices, 0-based. Every count is
// within the vertex limit, itself below 2^32 (Context::checkVertices), so kNone is free.
constexpr uint32_t kNone = UINT32_MAX;
struct Corner {
    uint32_t position, texcoord = kNone, normal = kNone;
    bool operator==(const Corner&) const = default;
};

struct CornerHash {
    size_t operator()(const Corner& c) const {
        return size_t(c.position) * 73856093u ^ size_t(c.texcoord) * 19349663u ^ size_t(c.normal) * 83492791u;
    }
};

class ObjReader {
public:
    ObjReader(std::span<const unsigned char> bytes, const Context& context) : scanner_(bytes, '#'), context_(context) {}

    MeshData read() {
        do {
            const std::string_view keyword = scanner_.tokenOnLine();
            if (keyword == "v") {
                readPosition();
            } else if (keyword == "vt") {
                push(texcoords_, readVector<2>(1));
            } else if (keyword == "vn") {
                push(normals_, readVector<3>(3));
            } else if (keyword == "f") {
                readFace();
            } else if (!keyword.empty()) {
                // Counted by kind for one note; a few kinds are named, the rest only counted.
                const std::string kind = quoted(keyword);
                if (ignored_.size() < kNamedKinds || ignored_.count(kind))
                    ++ignored_[kind];
                else
                    ++ignoredOthers_;
            }
        } while (scanner_.nextLine());
        if (!ignored_.empty()) {
            std::string kinds;
            for (const auto& [kind, count] : ignored_) kinds += (kinds.empty() ? "" : ", ") + kind + " x" + std::to_string(count);
            if (ignoredOthers_ > 0) kinds += ", " + std::to_string(ignoredOthers_) + " others";
            context_.note("ignored statements (" + kinds + "); mtllib is never read");
        }
        return build();
    }

private:
    Error fail(const std::string& what) const { return context_.fail("line " + std::to_string(scanner_.line()) + ": " + what); }

    // Texture coordinates and normals are held to the vertex limit too.
    template <typename T>
    void push(std::vector<T>& values, const T& value) {
        context_.checkVertices(values.size() + 1);
        values.push_back(value);
    }

    float readNumber() {
        const std::string_view token = scanner_.tokenOnLine();
        float value = 0.0f;
        if (token.empty()) throw fail("a number is missing");
        if (!parseNumber(token, value)) throw fail(quoted(token) + " is not a number");
        if (!std::isfinite(value)) throw fail("non-finite value " + quoted(token));
        return value;
    }

    // N components, of which the first `required` must be there; the rest default to 0.
    template <int N>
    glm::vec<N, float> readVector(int required) {
        glm::vec<N, float> value(0.0f);
        for (int i = 0; i < N; ++i) {
            if (i >= required && peekEndOfLine()) break;
            value[i] = readNumber();
        }
        return value;
    }

    bool peekEndOfLine() {
        TextScanner probe = scanner_;
        return probe.tokenOnLine().empty();
    }

    void readPosition() {
        context_.checkVertices(positions_.size() + 1);
        positions_.push_back(readVector<3>(3));
        // An optional w, or the r g b of the common vertex-colour extension.
        std::array<float, 3> extra{};
        size_t extras = 0;
        while (!peekEndOfLine()) {
            if (extras == 3) throw fail("a vertex has more than 6 values");
            extra[extras++] = readNumber();
        }
        if (extras == 3)
            colors_.push_back(glm::clamp(glm::vec3(extra[0], extra[1], extra[2]), 0.0f, 1.0f));
        else
            allColored_ = false;
    }

    // One index of a corner: 1-based, or negative counting back from the latest element.
    uint32_t resolve(std::string_view token, size_t count, const char* what) {
        int64_t index = 0;
        if (!parseNumber(token, index)) throw fail(quoted(token) + " is not an index");
        const int64_t resolved = index < 0 ? int64_t(count) + index : index - 1;
        if (index == 0 || resolved < 0 || resolved >= int64_t(count)) {
            throw fail(std::string(what) + " index " + std::to_string(index) + " out of range (" + std::to_string(count) +
                       " defined so far)");
        }
        return uint32_t(resolved);
    }

    void readFace() {
        polygon_.clear();
        for (std::string_view token = scanner_.tokenOnLine(); !token.empty(); token = scanner_.tokenOnLine()) {
            const size_t slash = token.find('/');
            Corner corner{resolve(token.substr(0, slash), positions_.size(), "vertex")};
            if (slash != std::string_view::npos) {
                const std::string_view rest = token.substr(slash + 1);
                const size_t second = rest.find('/');
                const std::string_view texcoord = rest.substr(0, second);
                if (!texcoord.empty()) corner.texcoord = resolve(texcoord, texcoords_.size(), "texture coordinate");
                if (second != std::string_view::npos) corner.normal = resolve(rest.substr(second + 1), normals_.size(), "normal");
            }
            if (corner.normal == kNone) cornersWithoutNormal_ = true;
            polygon_.push_back(corner);
            if (polygon_.size() >= 3) context_.checkTriangles(faceCorners_.size() / 3 + polygon_.size() - 2);
        }
        if (polygon_.size() < 3) throw fail("a face needs at least 3 vertices");
        for (size_t i = 1; i + 1 < polygon_.size(); ++i)
            faceCorners_.insert(faceCorners_.end(), {polygon_[0], polygon_[i], polygon_[i + 1]});
    }

    // One vertex per distinct corner; normals only when every corner has one. A position's
    // first corner keeps the position's index, so a file whose corners use one texture
    // coordinate and normal per position keeps its vertex order; other combinations are
    // appended.
    MeshData build() {
        const bool withNormals = !cornersWithoutNormal_, withTexcoords = !texcoords_.empty();
        const bool withColors = allColored_ && !colors_.empty();
        MeshData mesh;
        mesh.positions = std::move(positions_);
        if (withColors) mesh.colors = std::move(colors_);
        // Positions no face uses still need a unit normal.
        if (withNormals) mesh.normals.assign(mesh.positions.size(), glm::vec3(0, 0, 1));
        if (withTexcoords) mesh.uvs.assign(mesh.positions.size(), glm::vec2(0.0f));
        const auto setAttributes = [&](size_t vertex, const Corner& corner) {
            if (withNormals) mesh.normals[vertex] = normals_[size_t(corner.normal)];
            // OBJ's v is up from the bottom; glTF's, which the renderer follows, down from the top.
            if (withTexcoords && corner.texcoord != kNone) {
                const glm::vec2 uv = texcoords_[size_t(corner.texcoord)];
                mesh.uvs[vertex] = {uv.x, 1.0f - uv.y};
            }
        };
        std::vector<Corner> cornerOfPosition(mesh.positions.size(), Corner{kNone});
        std::unordered_map<Corner, uint32_t, CornerHash> furtherVertices;
        mesh.indices.reserve(faceCorners_.size());
        for (Corner corner : faceCorners_) {
            if (!withNormals) corner.normal = kNone;
            const size_t position = size_t(corner.position);
            if (cornerOfPosition[position].position == kNone) {
                cornerOfPosition[position] = corner;
                setAttributes(position, corner);
            }
            if (cornerOfPosition[position] == corner) {
                mesh.indices.push_back(uint32_t(position));
                continue;
            }
            const auto [found, added] = furtherVertices.try_emplace(corner, uint32_t(mesh.positions.size()));
            if (added) {
                context_.checkVertices(mesh.positions.size() + 1);
                const glm::vec3 point = mesh.positions[position];
                mesh.positions.push_back(point);
                if (withColors) mesh.colors.push_back(glm::vec3(mesh.colors[position]));
                if (withNormals) mesh.normals.emplace_back();
                if (withTexcoords) mesh.uvs.emplace_back();
                setAttributes(found->second, corner);
            }
            mesh.indices.push_back(found->second);
        }
        return mesh;
    }

    TextScanner scanner_;
    const Context& context_;
    std::vector<glm::vec3> positions_, normals_, colors_;
    std::vector<glm::vec2> texcoords_;
    bool allColored_ = true;
    bool cornersWithoutNormal_ = false;
    std::vector<Corner> polygon_, faceCorners_;
    static constexpr size_t kNamedKinds = 8;
    std::map<std::string, size_t> ignored_;
    size_t ignoredOthers_ = 0;
};

}  // namespace

MeshData readObj(std::span<const unsigned char> bytes, const Context& context) { return ObjReader(bytes, context).read(); }

}  // namespace lw::meshfile
