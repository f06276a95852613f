// PLY (ASCII, binary little- and big-endian): the `vertex` element's x, y, z, optional
// nx, ny, nz and red, green, blue, and the `face` element's vertex_indices (or
// vertex_index) lists, fan-triangulated. Every other element and property is skipped.
#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <optional>

#include "scene_mesh_files.hpp"

namespace lw::meshfile {

namespace {

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

enum class ScalarType { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };

std::optional<ScalarType> scalarType(std::string_view name) {
    static constexpr std::pair<std::string_view, ScalarType> kNames[] = {
        {"char", ScalarType::Int8},      {"int8", ScalarType::Int8},       {"uchar", ScalarType::Uint8},
        {"uint8", ScalarType::Uint8},    {"short", ScalarType::Int16},     {"int16", ScalarType::Int16},
        {"ushort", ScalarType::Uint16},  {"uint16", ScalarType::Uint16},   {"int", ScalarType::Int32},
        {"int32", ScalarType::Int32},    {"uint", ScalarType::Uint32},     {"uint32", ScalarType::Uint32},
        {"float", ScalarType::Float32},  {"float32", ScalarType::Float32}, {"double", ScalarType::Float64},
        {"float64", ScalarType::Float64}};
    for (const auto& [candidate, type] : kNames)
        if (candidate == name) return type;
    return std::nullopt;
}

size_t byteSize(ScalarType type) {
    switch (type) {
        case ScalarType::Int8:
        case ScalarType::Uint8: return 1;
        case ScalarType::Int16:
        case ScalarType::Uint16: return 2;
        case ScalarType::Int32:
        case ScalarType::Uint32:
        case ScalarType::Float32: return 4;
        case ScalarType::Float64: return 8;
    }
    return 0;
}

bool isInteger(ScalarType type) { return type != ScalarType::Float32 && type != ScalarType::Float64; }

// The largest value of an integer type, by which colours of that type are divided.
double integerMax(ScalarType type) {
    switch (type) {
        case ScalarType::Int8: return 127.0;
        case ScalarType::Uint8: return 255.0;
        case ScalarType::Int16: return 32767.0;
        case ScalarType::Uint16: return 65535.0;
        case ScalarType::Int32: return 2147483647.0;
        default: return 4294967295.0;
    }
}

struct Property {
    std::string name;
    ScalarType type;                      // of the value, or of a list's items
    std::optional<ScalarType> countType;  // set for a list
};

struct Element {
    std::string name;
    uint64_t count;
    std::vector<Property> properties;
};

struct Header {
    PlyFormat format;
    std::vector<Element> elements;
    size_t dataOffset;
};

// The values of a file's body in order, whatever its encoding; errors name the element
// being read.
class BodyReader {
public:
    BodyReader(std::span<const unsigned char> bytes, const Header& header, const Context& context)
        : bytes_(bytes),
          at_(header.dataOffset),
          format_(header.format),
          text_(bytes.subspan(header.dataOffset)),
          textBytes_(bytes.size() - header.dataOffset),
          context_(context) {}

    void setPosition(const Element& element, uint64_t index) {
        element_ = &element;
        index_ = index;
    }
    Error fail(const std::string& what) const {
        return context_.fail(element_->name + " " + std::to_string(index_) + ": " + what);
    }

    double read(ScalarType type) {
        if (format_ == PlyFormat::Ascii) return readText(type);
        const size_t size = byteSize(type);
        if (bytes_.size() - at_ < size) throw fail("the file ends early");
        std::array<unsigned char, 8> raw{};
        std::memcpy(raw.data(), bytes_.data() + at_, size);
        at_ += size;
        if (format_ == PlyFormat::BinaryBigEndian) std::reverse(raw.begin(), raw.begin() + ptrdiff_t(size));
        return decode(type, raw.data());
    }

    // Bytes (binary) or characters (ASCII) left, to check counts against before allocating.
    uint64_t remaining() const { return format_ == PlyFormat::Ascii ? textBytes_ - text_.offset() : bytes_.size() - at_; }

private:
    static double decode(ScalarType type, const unsigned char* raw) {
        const auto as = [raw]<typename T>(T) {
            T value;
            std::memcpy(&value, raw, sizeof value);
            return double(value);
        };
        switch (type) {
            case ScalarType::Int8: return as(int8_t());
            case ScalarType::Uint8: return as(uint8_t());
            case ScalarType::Int16: return as(int16_t());
            case ScalarType::Uint16: return as(uint16_t());
            case ScalarType::Int32: return as(int32_t());
            case ScalarType::Uint32: return as(uint32_t());
            case ScalarType::Float32: return as(float());
            case ScalarType::Float64: return as(double());
        }
        return 0.0;
    }

    double readText(ScalarType type) {
        const std::string_view token = text_.token();
        if (token.empty()) throw fail("the file ends early");
        double value = 0.0;
        if (isInteger(type)) {
            int64_t integer = 0;
            if (!parseNumber(token, integer)) throw fail(quoted(token) + " is not an integer");
            value = double(integer);
        } else if (!parseNumber(token, value)) {
            throw fail(quoted(token) + " is not a number");
        }
        return value;
    }

    std::span<const unsigned char> bytes_;
    size_t at_;
    PlyFormat format_;
    TextScanner text_;
    size_t textBytes_;
    const Context& context_;
    const Element* element_ = nullptr;
    uint64_t index_ = 0;
};

Header readHeader(std::span<const unsigned char> bytes, const Context& context) {
    TextScanner scanner(bytes);
    if (scanner.tokenOnLine() != "ply" || !scanner.tokenOnLine().empty()) throw context.fail("not a PLY file (no 'ply' line)");
    std::optional<PlyFormat> format;
    std::vector<Element> elements;
    const auto fail = [&](const std::string& what) {
        return context.fail("header line " + std::to_string(scanner.line()) + ": " + what);
    };
    for (;;) {
        if (!scanner.nextLine()) throw context.fail("the header has no end_header line");
        const std::string_view keyword = scanner.tokenOnLine();
        if (keyword == "end_header") break;
        if (keyword.empty() || keyword == "comment" || keyword == "obj_info") continue;
        if (keyword == "format") {
            const std::string_view name = scanner.tokenOnLine(), version = scanner.tokenOnLine();
            if (name == "ascii")
                format = PlyFormat::Ascii;
            else if (name == "binary_little_endian")
                format = PlyFormat::BinaryLittleEndian;
            else if (name == "binary_big_endian")
                format = PlyFormat::BinaryBigEndian;
            else
                throw fail("unknown format " + quoted(name));
            if (version != "1.0") throw fail("unknown format version " + quoted(version));
        } else if (keyword == "element") {
            const std::string name(scanner.tokenOnLine());
            uint64_t count = 0;
            if (name.empty() || !parseNumber(scanner.tokenOnLine(), count)) throw fail("an element needs a name and a count");
            elements.push_back({name, count, {}});
        } else if (keyword == "property") {
            if (elements.empty()) throw fail("a property before any element");
            const std::string_view first = scanner.tokenOnLine();
            Property property{};
            if (first == "list") {
                const auto countType = scalarType(scanner.tokenOnLine());
                const auto itemType = scalarType(scanner.tokenOnLine());
                if (!countType || !itemType || !isInteger(*countType))
                    throw fail("a list needs an integer count type and an item type");
                property.countType = countType;
                property.type = *itemType;
            } else if (const auto type = scalarType(first)) {
                property.type = *type;
            } else {
                throw fail("unknown property type " + quoted(first));
            }
            property.name = std::string(scanner.tokenOnLine());
            if (property.name.empty()) throw fail("a property needs a name");
            elements.back().properties.push_back(std::move(property));
        } else {
            throw fail("unknown keyword " + quoted(keyword));
        }
    }
    if (!format) throw context.fail("the header has no format line");
    scanner.nextLine();
    return {*format, std::move(elements), scanner.offset()};
}

// Where a vertex's values go: the index of each wanted property, if present.
struct VertexLayout {
    std::array<std::optional<size_t>, 3> position, normal, color;
};

VertexLayout vertexLayout(const Element& element, const Context& context) {
    VertexLayout layout;
    static constexpr std::array<std::array<std::string_view, 3>, 3> kNames{
        {{"x", "y", "z"}, {"nx", "ny", "nz"}, {"red", "green", "blue"}}};
    for (size_t p = 0; p < element.properties.size(); ++p) {
        const Property& property = element.properties[p];
        for (size_t group = 0; group < 3; ++group) {
            for (size_t axis = 0; axis < 3; ++axis) {
                if (property.name != kNames[group][axis]) continue;
                if (property.countType) throw context.fail("vertex property '" + property.name + "' is a list");
                (group == 0 ? layout.position : group == 1 ? layout.normal : layout.color)[axis] = p;
            }
        }
    }
    const auto complete = [](const std::array<std::optional<size_t>, 3>& slots) {
        return std::all_of(slots.begin(), slots.end(), [](const auto& slot) { return slot.has_value(); });
    };
    if (!complete(layout.position)) throw context.fail("the vertex element lacks x, y or z");
    if (!complete(layout.normal)) layout.normal = {};
    if (!complete(layout.color)) layout.color = {};
    return layout;
}

// The smallest encoding of one element, to check its count against the bytes left.
uint64_t minimumElementBytes(const Element& element, PlyFormat format) {
    uint64_t bytes = 0;
    for (const Property& property : element.properties)
        bytes += format == PlyFormat::Ascii ? 2 : byteSize(property.countType.value_or(property.type));
    return bytes;
}

class PlyReader {
public:
    PlyReader(std::span<const unsigned char> bytes, const Context& context)
        : header_(readHeader(bytes, context)), body_(bytes, header_, context), context_(context) {}

    MeshData read() {
        const Element* vertexElement = nullptr;
        for (const Element& element : header_.elements)
            if (element.name == "vertex") vertexElement = &element;
        if (!vertexElement) throw context_.fail("no vertex element");
        // Before anything is read: a vertex element without x, y and z (or without any
        // property, which the loop below would skip) has nothing for the faces to index.
        const VertexLayout layout = vertexLayout(*vertexElement, context_);
        vertexCount_ = vertexElement->count;
        context_.checkVertices(vertexCount_);
        for (const Element& element : header_.elements) {
            if (element.properties.empty()) continue;  // takes no bytes, whatever its count
            if (element.count > (body_.remaining() + 1) / minimumElementBytes(element, header_.format))
                throw context_.fail("element '" + element.name + "' claims " + std::to_string(element.count) +
                                    " entries, more than the file holds");
            if (&element == vertexElement)
                readVertices(element, layout);
            else if (element.name == "face")
                readFaces(element);
            else
                skip(element);
        }
        if (skippedFaces_ > 0) context_.note("skipped " + std::to_string(skippedFaces_) + " faces of fewer than 3 vertices");
        return std::move(mesh_);
    }

private:
    void readVertices(const Element& element, const VertexLayout& layout) {
        const bool withColors = layout.color[0].has_value();
        mesh_.positions.resize(element.count);
        if (layout.normal[0]) mesh_.normals.resize(element.count);
        if (withColors) mesh_.colors.resize(element.count);
        std::vector<double> values(element.properties.size());
        for (uint64_t v = 0; v < element.count; ++v) {
            body_.setPosition(element, v);
            for (size_t p = 0; p < element.properties.size(); ++p) values[p] = readProperty(element.properties[p]);
            for (int axis = 0; axis < 3; ++axis) {
                mesh_.positions[v][axis] = float(values[*layout.position[axis]]);
                if (layout.normal[0]) mesh_.normals[v][axis] = float(values[*layout.normal[axis]]);
                if (withColors) {
                    const ScalarType type = element.properties[*layout.color[axis]].type;
                    const double value = values[*layout.color[axis]];
                    if (!std::isfinite(value)) throw body_.fail("non-finite colour");
                    mesh_.colors[v][axis] = float(std::clamp(isInteger(type) ? value / integerMax(type) : value, 0.0, 1.0));
                }
            }
        }
    }

    void readFaces(const Element& element) {
        std::optional<size_t> indexList;
        for (size_t p = 0; p < element.properties.size(); ++p) {
            const Property& property = element.properties[p];
            if ((property.name == "vertex_indices" || property.name == "vertex_index") && property.countType) indexList = p;
        }
        if (!indexList) throw context_.fail("the face element has no vertex_indices list");
        if (!isInteger(element.properties[*indexList].type)) throw context_.fail("face vertex indices are not integers");
        std::vector<uint32_t> polygon;
        for (uint64_t f = 0; f < element.count; ++f) {
            body_.setPosition(element, f);
            for (size_t p = 0; p < element.properties.size(); ++p) {
                const Property& property = element.properties[p];
                if (p != *indexList) {
                    readProperty(property);
                    continue;
                }
                const uint64_t count = readCount(property);
                polygon.clear();
                for (uint64_t i = 0; i < count; ++i) {
                    const double index = body_.read(property.type);
                    if (index < 0 || index >= double(vertexCount_)) {
                        throw body_.fail("vertex index " + std::to_string(int64_t(index)) + " out of range (" +
                                         std::to_string(vertexCount_) + " vertices)");
                    }
                    polygon.push_back(uint32_t(index));
                }
                if (count < 3) {
                    ++skippedFaces_;
                    continue;
                }
                context_.checkTriangles(mesh_.indices.size() / 3 + count - 2);
                for (size_t i = 1; i + 1 < polygon.size(); ++i)
                    mesh_.indices.insert(mesh_.indices.end(), {polygon[0], polygon[i], polygon[i + 1]});
            }
        }
    }

    void skip(const Element& element) {
        for (uint64_t e = 0; e < element.count; ++e) {
            body_.setPosition(element, e);
            for (const Property& property : element.properties) readProperty(property);
        }
    }

    // A scalar's value; a list's items are read and dropped (0 is returned).
    double readProperty(const Property& property) {
        if (!property.countType) return body_.read(property.type);
        const uint64_t count = readCount(property);
        for (uint64_t i = 0; i < count; ++i) body_.read(property.type);
        return 0.0;
    }

    // A list's length, checked against the bytes left before its items are read.
    uint64_t readCount(const Property& property) {
        const double count = body_.read(*property.countType);
        const uint64_t itemBytes = header_.format == PlyFormat::Ascii ? 2 : byteSize(property.type);
        if (count < 0 || count > double(body_.remaining() / itemBytes + 1))
            throw body_.fail("list of " + std::to_string(int64_t(count)) + " items, more than the file holds");
        return uint64_t(count);
    }

    Header header_;
    BodyReader body_;
    const Context& context_;
    MeshData mesh_;
    uint64_t vertexCount_ = 0;
    uint64_t skippedFaces_ = 0;
};

}  // namespace

MeshData readPly(std::span<const unsigned char> bytes, const Context& context) { return PlyReader(bytes, context).read(); }

}  // namespace lw::meshfile
