#pragma once
// What the PLY, OBJ and STL readers share; private to the engine. Each reader turns the
// untrusted bytes of one file into MeshData, checking every count against SceneLimits
// before it allocates for it; buildMeshScene then makes the Scene.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "lightwarp/error.hpp"
#include "lightwarp/log.hpp"
#include "lightwarp/scene.hpp"

namespace lw::meshfile {

// Where a reader reports: errors and notes name `label`.
struct Context {
    const std::string& label;
    const SceneLimits& limits;
    const LogCallback& log;
    const ModelOptions& options;

    Error fail(const std::string& what) const { return Error(label + ": " + what); }
    void note(std::string what) const {
        if (log) log({LogLevel::Note, label, std::move(what)});
    }
    // Throws when `count` vertices or triangles would exceed the limits.
    void checkVertices(uint64_t count) const;
    void checkTriangles(uint64_t count) const;
};

// One indexed triangle mesh as read (lw::MeshArrays).
using MeshData = MeshArrays;

// scene_mesh_build.cpp: the Scene of a mesh file: finite positions, normals (computed when
// absent or unusable), vertex colours (ModelOptions::vertexColors), the default material,
// bounds.
Scene buildMeshScene(MeshData mesh, const Context& context);

// scene_ply.cpp, scene_obj.cpp, scene_stl.cpp.
MeshData readPly(std::span<const unsigned char> bytes, const Context& context);
MeshData readObj(std::span<const unsigned char> bytes, const Context& context);
MeshData readStl(std::span<const unsigned char> bytes, const Context& context);

// Whitespace-separated tokens of a text format, with the line they are on (1-based).
class TextScanner {
public:
    // `comment`, when not 0, starts a comment that runs to the end of its line (OBJ's '#').
    explicit TextScanner(std::span<const unsigned char> bytes, char comment = '\0')
        : text_(reinterpret_cast<const char*>(bytes.data()), bytes.size()), comment_(comment) {}

    // The next token on the current line; empty at the end of the line or at a comment.
    std::string_view tokenOnLine() {
        while (at_ < text_.size() && isBlank(text_[at_])) ++at_;
        if (comment_ != '\0' && at_ < text_.size() && text_[at_] == comment_)
            while (at_ < text_.size() && text_[at_] != '\n') ++at_;
        const size_t start = at_;
        while (at_ < text_.size() && !isBlank(text_[at_]) && text_[at_] != '\n' && (comment_ == '\0' || text_[at_] != comment_))
            ++at_;
        return text_.substr(start, at_ - start);
    }
    // The next token, on this line or a later one; empty at the end of the text.
    std::string_view token() {
        for (;;) {
            const std::string_view found = tokenOnLine();
            if (!found.empty() || !nextLine()) return found;
        }
    }
    // Moves to the start of the next line; false at the end of the text.
    bool nextLine() {
        const size_t end = text_.find('\n', at_);
        if (end == std::string_view::npos) {
            at_ = text_.size();
            return false;
        }
        at_ = end + 1;
        ++line_;
        return true;
    }
    bool atEnd() const { return at_ >= text_.size(); }
    size_t line() const { return line_; }
    size_t offset() const { return at_; }

private:
    static bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

    std::string_view text_;
    char comment_;
    size_t at_ = 0;
    size_t line_ = 1;
};

// A whole token as a number, false when it is not one (NaN and infinities parse: callers
// check finiteness where it matters).
template <typename T>
bool parseNumber(std::string_view token, T& value) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    return error == std::errc() && end == token.data() + token.size() && !token.empty();
}

// A token of the file for a message, in quotes: at most 32 characters, anything but
// printable ASCII shown as '?', so a binary file's bytes cannot garble the line.
inline std::string quoted(std::string_view token) {
    std::string text(token.substr(0, 32));
    for (char& c : text)
        if (c < ' ' || c > '~') c = '?';
    return "'" + text + (token.size() > 32 ? "...'" : "'");
}

inline bool isFinite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace lw::meshfile
