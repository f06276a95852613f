#pragma once
// Run-time GLSL -> SPIR-V through the glslang C++ API, with #include resolution against
// search paths, per-variant macro definitions, an on-disk SPIR-V cache, and reflection of
// the descriptor bindings, push constants and workgroup size from the SPIR-V itself (so a
// cached binary carries its layout too).
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace lw {

// What one compile may include (docs/limits.md). glslang expands whatever it is given: a cycle
// forever, and a file that includes another twice 2^depth times.
inline constexpr size_t kMaxShaderIncludeDepth = 32;
// #include expansions per compile, repeated files counted each time.
inline constexpr size_t kMaxShaderIncludes = 256;
// The main file and every expansion together.
inline constexpr uintmax_t kMaxShaderSourceBytes = uintmax_t(16) << 20;

// Macro definitions of one shader variant: NAME -> value ("" defines NAME as 1).
using ShaderDefines = std::map<std::string, std::string>;

// One member of a push-constant, uniform or storage block as the SPIR-V lays it out
// (docs/architecture.md, "Host and shader struct layouts"). Nested structs are flattened with
// dotted names, the struct itself listed first ("view", then "view.extent"); the members of
// an array of structs are named "lights[].vector" with the offset of element 0.
struct BlockMember {
    std::string name;
    uint32_t offset = 0;       // bytes from the start of the block
    uint32_t size = 0;         // bytes; 0 for a runtime-sized array; a struct's up to its last member's end
    uint32_t arrayStride = 0;  // ArrayStride of an array member, else 0
    bool isStruct = false;     // its members follow, named "name.member"
};

struct ShaderBinding {
    std::string name;                  // instance name, or the block name for an unnamed block instance
    std::string blockName;             // block type name for buffers, else empty
    uint32_t blockSize = 0;            // buffers: bytes before any runtime-sized array
    std::vector<BlockMember> members;  // buffers: the block's members
    uint32_t set = 0;
    uint32_t binding = 0;
    uint32_t count = 1;
    VkDescriptorType type = VK_DESCRIPTOR_TYPE_MAX_ENUM;
    VkFormat storageFormat = VK_FORMAT_UNDEFINED;  // format qualifier of a storage image
    VkShaderStageFlags stages = 0;
};

struct ShaderReflection {
    std::vector<ShaderBinding> bindings;  // sorted by (set, binding)
    uint32_t pushConstantSize = 0;
    VkShaderStageFlags pushConstantStages = 0;
    std::string pushConstantBlock;  // block type name
    std::vector<BlockMember> pushConstantMembers;
    std::array<uint32_t, 3> localSize{1, 1, 1};

    const ShaderBinding* find(const std::string& name) const;
    // Merges the bindings of another stage of the same program (the members stay the first
    // stage's: host layouts are checked against each stage's own reflection).
    void merge(const ShaderReflection& other);
};

ShaderReflection reflectSpirv(const std::vector<uint32_t>& spirv, VkShaderStageFlagBits stage);

struct ShaderBinary {
    std::filesystem::path path;
    VkShaderStageFlagBits stage = VK_SHADER_STAGE_COMPUTE_BIT;
    std::vector<uint32_t> spirv;
    ShaderReflection reflection;
    std::vector<std::filesystem::path> includes;  // every file #included, resolved
};

// Stage from the file extension: .comp, .vert, .frag.
VkShaderStageFlagBits shaderStageFromPath(const std::filesystem::path& path);

// Where the nodes' GLSL sources are, as the build system that found lightwarp knows it:
// the source tree's shaders/ for targets of lightwarp's own build, the installed
// <prefix>/share/lightwarp/shaders for consumers of the CMake package or of lightwarp.pc
// (both define LIGHTWARP_PACKAGE_SHADER_DIR for the consumer). The library itself holds
// no path: this is inline, compiled into the program that calls it.
inline std::vector<std::filesystem::path> packageShaderPaths() {
#ifdef LIGHTWARP_PACKAGE_SHADER_DIR
    return {LIGHTWARP_PACKAGE_SHADER_DIR};
#else
    return {};
#endif
}

class ShaderCompiler {
public:
    // `searchPaths` resolve both shader paths and #include "..." (after the including
    // file's own folder). An empty `cacheDirectory` disables the on-disk cache.
    ShaderCompiler(std::vector<std::filesystem::path> searchPaths, std::filesystem::path cacheDirectory);
    // Search path: LIGHTWARP_SHADER_PATH (':'-separated) first, then `searchPaths` (by
    // default the package's own GLSL, see packageShaderPaths()); cache in
    // LIGHTWARP_SHADER_CACHE or $XDG_CACHE_HOME/lightwarp/spirv (~/.cache/...).
    static ShaderCompiler fromEnvironment(std::vector<std::filesystem::path> searchPaths = packageShaderPaths());
    ~ShaderCompiler();
    ShaderCompiler(ShaderCompiler&&) noexcept = default;
    ShaderCompiler& operator=(ShaderCompiler&&) noexcept = default;

    // Throws lw::Error "path:line: message" naming the file that holds the error.
    ShaderBinary compile(const std::filesystem::path& shader, const ShaderDefines& defines = {});

    std::filesystem::path resolve(const std::filesystem::path& shader) const;
    const std::vector<std::filesystem::path>& searchPaths() const { return searchPaths_; }
    const std::filesystem::path& cacheDirectory() const { return cacheDirectory_; }
    uint64_t cacheHits() const { return cacheHits_; }
    uint64_t compilations() const { return compilations_; }

private:
    std::vector<std::filesystem::path> searchPaths_;
    std::filesystem::path cacheDirectory_;
    uint64_t cacheHits_ = 0;
    uint64_t compilations_ = 0;
};

}  // namespace lw
