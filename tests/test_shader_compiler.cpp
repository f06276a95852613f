// The shader toolchain: error locations through includes, missing includes, the on-disk
// cache, and reflection of descriptor layouts.
#include <fstream>

#include "gpu_test.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/pipeline.hpp"

namespace lw {
namespace {

namespace fs = std::filesystem;

std::string compileError(ShaderCompiler& compiler, const fs::path& shader) {
    try {
        compiler.compile(shader);
    } catch (const Error& error) {
        return error.what();
    }
    return "";
}

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(ShaderCompiler, ErrorInIncludedFileNamesThatFileAndLine) {
    ShaderCompiler& compiler = test::shaderCompiler();
    const std::string message = compileError(compiler, "broken/uses_bad_include.comp");
    EXPECT_NE(message.find("bad_helper.glsl:4:"), std::string::npos) << message;
    EXPECT_NE(message.find("undefined_name"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
}

TEST(ShaderCompiler, MissingIncludeNamesTheMissingFile) {
    const std::string message = compileError(test::shaderCompiler(), "broken/uses_missing_include.comp");
    EXPECT_NE(message.find("no_such_file.glsl"), std::string::npos) << message;
    EXPECT_NE(message.find("uses_missing_include.comp"), std::string::npos) << message;
}

TEST(ShaderCompiler, MissingShaderIsNamed) {
    const std::string message = compileError(test::shaderCompiler(), "does/not/exist.comp");
    EXPECT_NE(message.find("shader not found: does/not/exist.comp"), std::string::npos) << message;
}

// docs/limits.md: glslang expands whatever it is given, a cycle forever.
TEST(ShaderCompiler, IncludeNestingIsBounded) {
    const fs::path dir = test::makeTempDir("lightwarp-includes");
    const auto chain = [&](size_t depth) {
        const std::string name = "chain" + std::to_string(depth);
        writeText(dir / (name + ".comp"), "#version 450\n#include \"" + name + "_1.glsl\"\nvoid main() {}\n");
        for (size_t level = 1; level <= depth; ++level) {
            const std::string next = level < depth ? "#include \"" + name + "_" + std::to_string(level + 1) + ".glsl\"\n" : "";
            writeText(dir / (name + "_" + std::to_string(level) + ".glsl"),
                      next + "const int k" + std::to_string(level) + " = 1;\n");
        }
        return name + ".comp";
    };
    ShaderCompiler compiler({dir}, {});
    EXPECT_EQ(compiler.compile(chain(kMaxShaderIncludeDepth)).includes.size(), kMaxShaderIncludeDepth);
    const std::string tooDeep = compileError(compiler, chain(kMaxShaderIncludeDepth + 1));
    EXPECT_NE(tooDeep.find("nested deeper than 32 levels"), std::string::npos) << tooDeep;
}

TEST(ShaderCompiler, AnIncludeCycleIsAnErrorNamingTheChain) {
    const fs::path dir = test::makeTempDir("lightwarp-include-cycle");
    writeText(dir / "cycle.comp", "#version 450\n#include \"a.glsl\"\nvoid main() {}\n");
    writeText(dir / "a.glsl", "#include \"b.glsl\"\n");
    writeText(dir / "b.glsl", "#include \"a.glsl\"\n");
    // Guarded, as C headers are: still a cycle.
    writeText(dir / "self.comp", "#version 450\n#include \"self.glsl\"\nvoid main() {}\n");
    writeText(dir / "self.glsl", "#ifndef SELF\n#define SELF\n#include \"self.glsl\"\n#endif\n");
    ShaderCompiler compiler({dir}, {});
    const std::string cycle = compileError(compiler, "cycle.comp");
    EXPECT_NE(cycle.find("cycle.comp: include cycle: cycle.comp -> a.glsl -> b.glsl -> a.glsl"), std::string::npos) << cycle;
    const std::string self = compileError(compiler, "self.comp");
    EXPECT_NE(self.find("self.comp: include cycle: self.comp -> self.glsl -> self.glsl"), std::string::npos) << self;
}

// A file that includes another twice, down 20 levels, is no cycle but 2^20 expansions.
TEST(ShaderCompiler, IncludeExpansionsAreBoundedPerCompile) {
    const fs::path dir = test::makeTempDir("lightwarp-include-doubling");
    constexpr int kLevels = 20;
    writeText(dir / "doubling.comp", "#version 450\n#include \"level1.glsl\"\nvoid main() {}\n");
    for (int level = 1; level <= kLevels; ++level) {
        const std::string next = "#include \"level" + std::to_string(level + 1) + ".glsl\"\n";
        writeText(dir / ("level" + std::to_string(level) + ".glsl"), level < kLevels ? next + next : "\n");
    }
    ShaderCompiler compiler({dir}, {});
    const std::string message = compileError(compiler, "doubling.comp");
    EXPECT_NE(message.find("doubling.comp: more than 256 #include expansions (at doubling.comp -> level1.glsl"),
              std::string::npos)
        << message;
    // Below the bound the same shape compiles: 2^7 - 1 expansions.
    writeText(dir / "level7.glsl", "\n");
    EXPECT_EQ(compiler.compile("doubling.comp").includes.size(), 7u) << "distinct files";
}

TEST(ShaderCompiler, IncludedBytesAreBoundedPerCompile) {
    const fs::path dir = test::makeTempDir("lightwarp-include-bytes");
    const std::string comment = "// " + std::string(size_t(1) << 20, 'x') + "\n";
    std::string includes;
    for (int i = 0; i < 17; ++i) {
        writeText(dir / ("big" + std::to_string(i) + ".glsl"), comment);
        includes += "#include \"big" + std::to_string(i) + ".glsl\"\n";
    }
    writeText(dir / "big.comp", "#version 450\n" + includes + "void main() {}\n");
    ShaderCompiler compiler({dir}, {});
    const std::string message = compileError(compiler, "big.comp");
    EXPECT_NE(message.find("big.comp: more than 16 MiB of source with its includes (at big.comp -> big15.glsl)"),
              std::string::npos)
        << message;
}

TEST(ShaderCompiler, DefinesSelectVariants) {
    const fs::path dir = test::makeTempDir("lightwarp-variants");
    writeText(dir / "variant.comp",
              "#version 450\nlayout(local_size_x = WIDTH) in;\n"
              "#ifdef WITH_IMAGE\nlayout(binding = 0, r32f) uniform writeonly image2D target;\n#endif\n"
              "void main() {\n#ifdef WITH_IMAGE\n imageStore(target, ivec2(0), vec4(1));\n#endif\n}\n");
    ShaderCompiler compiler({dir}, {});
    const ShaderBinary plain = compiler.compile("variant.comp", {{"WIDTH", "16"}});
    const ShaderBinary withImage = compiler.compile("variant.comp", {{"WIDTH", "32"}, {"WITH_IMAGE", ""}});
    EXPECT_EQ(plain.reflection.localSize[0], 16u);
    EXPECT_TRUE(plain.reflection.bindings.empty());
    EXPECT_EQ(withImage.reflection.localSize[0], 32u);
    ASSERT_EQ(withImage.reflection.bindings.size(), 1u);
    EXPECT_EQ(withImage.reflection.bindings[0].name, "target");
}

TEST(ShaderCompiler, CacheHitIsIdenticalAndChangedIncludeInvalidates) {
    const fs::path dir = test::makeTempDir("lightwarp-cache-src");
    const fs::path cache = test::makeTempDir("lightwarp-cache");
    writeText(dir / "scale.glsl", "float scaleOf(float x) { return 2.0 * x; }\n");
    writeText(dir / "main.comp",
              "#version 450\nlayout(local_size_x = 1) in;\n#include \"scale.glsl\"\n"
              "layout(binding = 0) buffer Data { float v[]; };\nvoid main() { v[0] = scaleOf(v[0]); }\n");

    ShaderCompiler first({dir}, cache);
    const ShaderBinary compiled = first.compile("main.comp");
    EXPECT_EQ(first.compilations(), 1u);
    ASSERT_EQ(compiled.includes.size(), 1u);

    ShaderCompiler second({dir}, cache);  // a new process would see the same cache
    const ShaderBinary cached = second.compile("main.comp");
    EXPECT_EQ(second.cacheHits(), 1u);
    EXPECT_EQ(second.compilations(), 0u);
    EXPECT_EQ(cached.spirv, compiled.spirv);
    ASSERT_EQ(cached.reflection.bindings.size(), 1u);
    EXPECT_EQ(cached.reflection.bindings[0].blockName, "Data");

    writeText(dir / "scale.glsl", "float scaleOf(float x) { return 3.0 * x + 1.0; }\n");
    const ShaderBinary recompiled = second.compile("main.comp");
    EXPECT_EQ(second.compilations(), 1u);
    EXPECT_NE(recompiled.spirv, compiled.spirv);

    const ShaderBinary otherDefines = second.compile("main.comp", {{"UNUSED", "1"}});
    EXPECT_EQ(second.compilations(), 2u) << "defines are part of the key";
    (void)otherDefines;
}

TEST(ShaderReflection, SeveralBindingsOfDifferentTypes) {
    const ShaderBinary binary = test::shaderCompiler().compile("bindings_mix.comp");
    const ShaderReflection& r = binary.reflection;
    EXPECT_EQ(r.localSize, (std::array<uint32_t, 3>{4, 2, 1}));
    EXPECT_EQ(r.pushConstantSize, 64u + 12u + 4u + 4u);
    ASSERT_EQ(r.bindings.size(), 6u);
    struct Expected {
        const char* name;
        uint32_t set, binding, count;
        VkDescriptorType type;
        VkFormat format;
    };
    const Expected expected[] = {
        {"camera", 0, 0, 1, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_FORMAT_UNDEFINED},
        {"normalImage", 0, 1, 1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_FORMAT_R16G16B16A16_SFLOAT},
        {"Particles", 0, 3, 1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_FORMAT_UNDEFINED},
        {"environment", 1, 0, 1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_FORMAT_UNDEFINED},
        {"depthOut", 1, 2, 1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_FORMAT_R32_SFLOAT},
        {"lut", 1, 4, 3, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_FORMAT_UNDEFINED},
    };
    for (size_t i = 0; i < std::size(expected); ++i) {
        SCOPED_TRACE(expected[i].name);
        EXPECT_EQ(r.bindings[i].name, expected[i].name);
        EXPECT_EQ(r.bindings[i].set, expected[i].set);
        EXPECT_EQ(r.bindings[i].binding, expected[i].binding);
        EXPECT_EQ(r.bindings[i].count, expected[i].count);
        EXPECT_EQ(r.bindings[i].type, expected[i].type);
        EXPECT_EQ(r.bindings[i].storageFormat, expected[i].format);
    }
}

using ReflectedLayout = test::GpuTest;

TEST_F(ReflectedLayout, PipelineFromReflectionPassesValidation) {
    // Creating the layouts and the pipeline from reflection must satisfy the validation layer.
    ComputePipeline pipeline(context(), compiler(), "bindings_mix.comp");
    EXPECT_NE(pipeline.handle(), VK_NULL_HANDLE);
}

}  // namespace
}  // namespace lw
