#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <regex>
#include <sstream>

#include "lightwarp/atomic_file.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/shader.hpp"

namespace fs = std::filesystem;

namespace lw {
namespace {

// Bumped whenever the compile settings below change, so stale cache entries miss.
constexpr const char* kCompileSettingsTag = "glslang-vk1.2-spv1.5-v1";

std::string readText(const fs::path& path) {
    std::ifstream file(path, std::ios::binary);
    if (!file) throw Error("cannot read shader " + path.string());
    std::ostringstream text;
    text << file.rdbuf();
    return text.str();
}

// The text of `path` if it holds at most `budget` bytes, reading no further; else nothing.
std::optional<std::string> readWithin(const fs::path& path, uintmax_t budget) {
    std::ifstream file(path, std::ios::binary);
    if (!file) throw Error("cannot read shader " + path.string());
    std::string text;
    std::array<char, 1 << 16> chunk;
    while (file.read(chunk.data(), chunk.size()) || file.gcount() > 0) {
        const auto count = static_cast<size_t>(file.gcount());
        if (text.size() + count > budget) return std::nullopt;
        text.append(chunk.data(), count);
    }
    return text;
}

// 64-bit FNV-1a; two seeds make a 128-bit key, plenty for a local cache.
struct Fnv {
    uint64_t state;
    void add(std::string_view bytes) {
        for (unsigned char c : bytes) {
            state ^= c;
            state *= 0x100000001b3ull;
        }
        state ^= 0xff;  // separator so "ab"+"c" differs from "a"+"bc"
        state *= 0x100000001b3ull;
    }
};

std::string hashHex(std::string_view bytes) {
    Fnv a{0xcbf29ce484222325ull}, b{0x84222325cbf29ce4ull};
    a.add(bytes);
    b.add(bytes);
    char text[33];
    std::snprintf(text, sizeof text, "%016llx%016llx", static_cast<unsigned long long>(a.state),
                  static_cast<unsigned long long>(b.state));
    return text;
}

EShLanguage glslangStage(VkShaderStageFlagBits stage) {
    switch (stage) {
        case VK_SHADER_STAGE_VERTEX_BIT: return EShLangVertex;
        case VK_SHADER_STAGE_FRAGMENT_BIT: return EShLangFragment;
        default: return EShLangCompute;
    }
}

void initializeGlslangOnce() {
    static std::once_flag once;
    std::call_once(once, [] {
        glslang::InitializeProcess();
        std::atexit([] { glslang::FinalizeProcess(); });
    });
}

// Resolves #include against the includer's folder, then the search paths, and bounds what one
// compile may include (docs/limits.md): nesting, cycles, and the files and bytes in all. glslang
// follows whatever it is given, so without these a file that includes itself twice would expand
// 2^depth times. The first refusal ends every later include at once; compile() reports it.
class Includer : public glslang::TShader::Includer {
public:
    Includer(const std::vector<fs::path>& searchPaths, const fs::path& mainFile, size_t mainBytes)
        : searchPaths_(searchPaths), stack_{mainFile}, bytes_(mainBytes) {}

    IncludeResult* includeLocal(const char* headerName, const char* includerName, size_t inclusionDepth) override {
        if (!refusal_.empty()) return nullptr;
        // Depth d: the main file and d - 1 includes are open; deeper ones have ended.
        stack_.resize(std::min(stack_.size(), inclusionDepth));
        if (inclusionDepth > kMaxShaderIncludeDepth)
            return refuse("#include \"" + std::string(headerName) + "\" nested deeper than " +
                          std::to_string(kMaxShaderIncludeDepth) + " levels");
        const std::optional<fs::path> found = find(headerName, includerName);
        if (!found) return refuse("include file not found: \"" + std::string(headerName) + "\"");
        if (std::find(stack_.begin(), stack_.end(), *found) != stack_.end()) return refuse("include cycle: " + chain(*found));
        if (++includes_ > kMaxShaderIncludes)
            return refuse("more than " + std::to_string(kMaxShaderIncludes) + " #include expansions (at " + chain(*found) + ")");
        std::optional<std::string> text;
        try {
            text = readWithin(*found, kMaxShaderSourceBytes - bytes_);
        } catch (const Error& error) {
            return refuse(error.what());  // not through glslang
        }
        if (!text)
            return refuse("more than " + std::to_string(kMaxShaderSourceBytes >> 20) + " MiB of source with its includes (at " +
                          chain(*found) + ")");
        auto content = std::make_unique<std::string>(std::move(*text));
        bytes_ += content->size();
        stack_.push_back(*found);
        resolved_.push_back(*found);
        auto name = std::make_unique<std::string>(found->string());
        auto* result = new IncludeResult(*name, content->data(), content->size(), nullptr);
        owned_.push_back({std::move(content), std::move(name)});
        return result;
    }
    IncludeResult* includeSystem(const char* headerName, const char* includerName, size_t depth) override {
        return includeLocal(headerName, includerName, depth);
    }
    void releaseInclude(IncludeResult* result) override { delete result; }

    const std::vector<fs::path>& resolved() const { return resolved_; }
    // Why an include was refused (the first refusal), or "".
    const std::string& refusal() const { return refusal_; }

private:
    struct Owned {
        std::unique_ptr<std::string> content;
        std::unique_ptr<std::string> name;
    };
    IncludeResult* refuse(std::string why) {
        refusal_ = std::move(why);
        return nullptr;  // glslang reports a failure; compile() replaces it with refusal_
    }
    std::optional<fs::path> find(const char* headerName, const char* includerName) const {
        std::vector<fs::path> candidates;
        if (includerName && *includerName) candidates.push_back(fs::path(includerName).parent_path() / headerName);
        for (const fs::path& dir : searchPaths_) candidates.push_back(dir / headerName);
        for (const fs::path& candidate : candidates) {
            std::error_code error;
            if (fs::is_regular_file(candidate, error)) return fs::weakly_canonical(candidate);
        }
        return std::nullopt;
    }
    // "a.comp -> b.glsl -> next": the open includes, then `next`, by file name.
    std::string chain(const fs::path& next) const {
        std::string text;
        for (const fs::path& open : stack_) text += open.filename().string() + " -> ";
        return text + next.filename().string();
    }

    const std::vector<fs::path>& searchPaths_;
    std::vector<fs::path> stack_;  // the main file, then the includes open at the current one
    size_t includes_ = 0;
    uintmax_t bytes_ = 0;
    std::vector<fs::path> resolved_;
    std::vector<Owned> owned_;
    std::string refusal_;
};

// glslang logs "ERROR: <file>:<line>: <message>"; keep the first error as one line,
// "file:line: message", and count the rest.
std::string firstErrorLine(const std::string& log, const fs::path& mainFile) {
    static const std::regex errorLine(R"(ERROR: (.*?):(\d+): (.*))");
    std::istringstream lines(log);
    std::string line, first;
    int errors = 0;
    while (std::getline(lines, line)) {
        std::smatch match;
        if (!std::regex_match(line, match, errorLine)) continue;
        if (match[3].str().find("compilation terminated") != std::string::npos) continue;
        if (errors++ == 0) {
            std::string file = match[1].str();
            if (file.empty() || file == "0") file = mainFile.string();
            first = file + ":" + match[2].str() + ": " + match[3].str();
        }
    }
    if (first.empty()) {
        std::string flat = log;
        for (char& c : flat)
            if (c == '\n') c = ' ';
        return mainFile.string() + ": " + flat;
    }
    if (errors > 1) first += " (and " + std::to_string(errors - 1) + " more errors)";
    return first;
}

std::string definesPreamble(const ShaderDefines& defines) {
    std::string preamble = "#extension GL_GOOGLE_include_directive : require\n";
    for (const auto& [name, value] : defines) preamble += "#define " + name + " " + (value.empty() ? "1" : value) + "\n";
    return preamble;
}

// Cache entry: text header with one "include <hash> <path>" line per included file,
// then a "spirv <word count>" line and the raw words.
struct CacheEntry {
    std::vector<std::pair<std::string, fs::path>> includes;
    std::vector<uint32_t> spirv;
};

std::optional<CacheEntry> readCacheEntry(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return std::nullopt;
    CacheEntry entry;
    std::string keyword;
    while (in >> keyword) {
        if (keyword == "include") {
            std::string hash, path;
            in >> hash;
            in.get();
            std::getline(in, path);
            entry.includes.emplace_back(hash, path);
        } else if (keyword == "spirv") {
            size_t words = 0;
            in >> words;
            in.get();
            if (words == 0 || words > (64u << 20)) return std::nullopt;
            entry.spirv.resize(words);
            if (!in.read(reinterpret_cast<char*>(entry.spirv.data()), std::streamsize(words * 4))) return std::nullopt;
            return entry;
        } else {
            return std::nullopt;
        }
    }
    return std::nullopt;
}

bool includesUnchanged(const CacheEntry& entry) {
    for (const auto& [hash, path] : entry.includes) {
        std::error_code error;
        if (!fs::is_regular_file(path, error) || hashHex(readText(path)) != hash) return false;
    }
    return true;
}

void writeCacheEntry(const fs::path& file, const ShaderBinary& binary) {
    std::string bytes;
    for (const fs::path& include : binary.includes)
        bytes += "include " + hashHex(readText(include)) + " " + include.string() + "\n";
    bytes += "spirv " + std::to_string(binary.spirv.size()) + "\n";
    bytes.append(reinterpret_cast<const char*>(binary.spirv.data()), binary.spirv.size() * 4);
    try {
        ensureParentDirectory(file);
        writeFileAtomically(file, bytes);
    } catch (const Error&) {
        // A read-only cache location only costs recompiles.
    }
}

}  // namespace

VkShaderStageFlagBits shaderStageFromPath(const fs::path& path) {
    const std::string extension = path.extension().string();
    if (extension == ".comp") return VK_SHADER_STAGE_COMPUTE_BIT;
    if (extension == ".vert") return VK_SHADER_STAGE_VERTEX_BIT;
    if (extension == ".frag") return VK_SHADER_STAGE_FRAGMENT_BIT;
    throw Error("shader " + path.string() + ": unknown stage (expected .comp, .vert or .frag)");
}

ShaderCompiler::ShaderCompiler(std::vector<fs::path> searchPaths, fs::path cacheDirectory)
    : searchPaths_(std::move(searchPaths)), cacheDirectory_(std::move(cacheDirectory)) {
    initializeGlslangOnce();
}

ShaderCompiler::~ShaderCompiler() = default;

ShaderCompiler ShaderCompiler::fromEnvironment(std::vector<fs::path> searchPaths) {
    std::vector<fs::path> paths;
    if (const char* list = std::getenv("LIGHTWARP_SHADER_PATH")) {
        std::stringstream stream(list);
        for (std::string item; std::getline(stream, item, ':');)
            if (!item.empty()) paths.emplace_back(item);
    }
    paths.insert(paths.end(), searchPaths.begin(), searchPaths.end());
    fs::path cache;
    if (const char* dir = std::getenv("LIGHTWARP_SHADER_CACHE"))
        cache = dir;
    else if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
        cache = fs::path(xdg) / "lightwarp" / "spirv";
    else if (const char* home = std::getenv("HOME"); home && *home)
        cache = fs::path(home) / ".cache" / "lightwarp" / "spirv";
    return ShaderCompiler(std::move(paths), std::move(cache));
}

fs::path ShaderCompiler::resolve(const fs::path& shader) const {
    std::error_code error;
    if (shader.is_absolute()) {
        if (fs::is_regular_file(shader, error)) return shader;
    } else {
        for (const fs::path& dir : searchPaths_)
            if (fs::is_regular_file(dir / shader, error)) return fs::weakly_canonical(dir / shader);
    }
    std::string searched;
    for (const fs::path& dir : searchPaths_) searched += (searched.empty() ? "" : ", ") + dir.string();
    throw Error("shader not found: " + shader.string() + " (searched " + (searched.empty() ? "no folder" : searched) +
                "; LIGHTWARP_SHADER_PATH adds folders)");
}

ShaderBinary ShaderCompiler::compile(const fs::path& shader, const ShaderDefines& defines) {
    ShaderBinary binary;
    binary.path = resolve(shader);
    binary.stage = shaderStageFromPath(binary.path);
    const std::optional<std::string> text = readWithin(binary.path, kMaxShaderSourceBytes);
    if (!text)
        throw Error("shader " + binary.path.string() + ": larger than " + std::to_string(kMaxShaderSourceBytes >> 20) + " MiB");
    const std::string& source = *text;
    const std::string preamble = definesPreamble(defines);

    fs::path cacheFile;
    if (!cacheDirectory_.empty()) {
        cacheFile =
            cacheDirectory_ /
            (hashHex(std::string(kCompileSettingsTag) + '\0' + binary.path.string() + '\0' + source + '\0' + preamble) + ".spvc");
        if (auto entry = readCacheEntry(cacheFile); entry && includesUnchanged(*entry)) {
            ++cacheHits_;
            binary.spirv = std::move(entry->spirv);
            for (auto& include : entry->includes) binary.includes.push_back(include.second);
            binary.reflection = reflectSpirv(binary.spirv, binary.stage);
            return binary;
        }
    }

    ++compilations_;
    const EShLanguage stage = glslangStage(binary.stage);
    glslang::TShader glsl(stage);
    const std::string mainName = binary.path.string();
    const char* sources[] = {source.c_str()};
    const int lengths[] = {static_cast<int>(source.size())};
    const char* names[] = {mainName.c_str()};
    glsl.setStringsWithLengthsAndNames(sources, lengths, names, 1);
    glsl.setPreamble(preamble.c_str());
    glsl.setEnvInput(glslang::EShSourceGlsl, stage, glslang::EShClientVulkan, 100);
    glsl.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_2);
    // SPIR-V 1.5: 1.6 would emit LocalSizeId, which needs maintenance4 on the device.
    glsl.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_5);
    const auto messages = static_cast<EShMessages>(EShMsgSpvRules | EShMsgVulkanRules);
    Includer includer(searchPaths_, binary.path, source.size());
    if (!glsl.parse(GetDefaultResources(), 450, false, messages, includer)) {
        if (!includer.refusal().empty()) throw Error(mainName + ": " + includer.refusal());
        throw Error(firstErrorLine(glsl.getInfoLog(), binary.path));
    }
    glslang::TProgram program;
    program.addShader(&glsl);
    if (!program.link(messages)) throw Error(firstErrorLine(program.getInfoLog(), binary.path));
    glslang::SpvOptions options;
    options.validate = false;
    spv::SpvBuildLogger logger;
    glslang::GlslangToSpv(*program.getIntermediate(stage), binary.spirv, &logger, &options);
    if (binary.spirv.empty()) throw Error(mainName + ": SPIR-V generation failed: " + logger.getAllMessages());

    std::vector<fs::path> includes = includer.resolved();
    std::sort(includes.begin(), includes.end());
    includes.erase(std::unique(includes.begin(), includes.end()), includes.end());
    binary.includes = std::move(includes);
    binary.reflection = reflectSpirv(binary.spirv, binary.stage);
    if (!cacheFile.empty()) writeCacheEntry(cacheFile, binary);
    return binary;
}

}  // namespace lw
