// The checks on an untrusted glTF file that tinygltf itself skips or makes too late: sizes,
// GLB chunks, JSON nesting, and where the files and buffer views it follows lead.
#include <algorithm>
#include <cctype>
#include <cstring>
#include <limits>
#include <optional>

#include <nlohmann/json.hpp>

#include "scene_gltf.hpp"

namespace lw::gltf {

namespace {

using json = nlohmann::json;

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

}  // namespace

uint64_t maxFileBytes(const SceneLimits& limits) {
    return std::min<uint64_t>(limits.maxFileBytes, std::numeric_limits<uint32_t>::max());
}

void checkBeforeParsing(std::span<const unsigned char> bytes, bool binary, const SceneLimits& limits, const std::string& label) {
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
}

}  // namespace lw::gltf
