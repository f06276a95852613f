// Block-member reflection against offsets derived by hand from the GLSL layout rules, and the
// host-layout check that pipeline creation runs (docs/architecture.md, "Host and shader
// struct layouts"). CPU-only except the last test, which creates a pipeline.
#include <cstddef>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "gpu_test.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/host_layout.hpp"
#include "lightwarp/pipeline.hpp"

namespace lw {
namespace {

struct Expected {
    const char* name;
    uint32_t offset, size, arrayStride;
};

void expectMembers(const std::vector<BlockMember>& members, const std::vector<Expected>& expected) {
    ASSERT_EQ(members.size(), expected.size());
    for (size_t i = 0; i < expected.size(); ++i) {
        SCOPED_TRACE(expected[i].name);
        EXPECT_EQ(members[i].name, expected[i].name);
        EXPECT_EQ(members[i].offset, expected[i].offset);
        EXPECT_EQ(members[i].size, expected[i].size);
        EXPECT_EQ(members[i].arrayStride, expected[i].arrayStride);
    }
}

const ShaderReflection& layoutsReflection() {
    static const ShaderBinary binary = test::shaderCompiler().compile("block_layouts.comp");
    return binary.reflection;
}

// Offsets by the rules of the GLSL 4.60 spec, 7.6.2.2 (std140) and std430's differences:
// a scalar aligns to its size N (4); vec2 to 2N; vec3 and vec4 to 4N (16). An array's
// elements align to the element's alignment, rounded up to vec4's (16) in std140 only; its
// stride is the aligned element size. A matrix is an array of its column vectors. A struct
// aligns to its largest member alignment (rounded up to 16 in std140); the member after it
// starts at a multiple of that alignment past the struct's end (the struct is padded).
// Inner { vec3 direction; float weight; vec2 uv; }: direction 0 (12 bytes), weight 12,
// uv 16 (aligned 8): 24 bytes of members, alignment 16, so 32 bytes padded in both layouts.
TEST(BlockLayoutReflection, Std140OffsetsMatchTheHandDerivation) {
    const ShaderBinding* ubo = layoutsReflection().find("Std140Block");
    ASSERT_NE(ubo, nullptr);
    EXPECT_EQ(ubo->type, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER);
    expectMembers(ubo->members, {
                                    {"a", 0, 12, 0},        // vec3: aligned 16
                                    {"b", 12, 4, 0},        // a float fits in vec3's last 4 bytes
                                    {"pairs", 16, 48, 16},  // vec2[3]: stride rounded up to 16
                                    {"c", 64, 4, 0},        // 16 + 3 x 16
                                    {"inner", 80, 24, 0},   // 68 rounded up to 16
                                    {"inner.direction", 80, 12, 0},
                                    {"inner.weight", 92, 4, 0},
                                    {"inner.uv", 96, 8, 0},
                                    {"m", 112, 48, 0},  // 80 + 32 (padded struct); 3 columns of 16
                                    {"d", 160, 4, 0},
                                });
    EXPECT_EQ(ubo->blockSize, 164u);
}

TEST(BlockLayoutReflection, Std430OffsetsMatchTheHandDerivation) {
    const ShaderBinding* ssbo = layoutsReflection().find("Std430Block");
    ASSERT_NE(ssbo, nullptr);
    EXPECT_EQ(ssbo->type, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
    expectMembers(ssbo->members, {
                                     {"a", 0, 12, 0},
                                     {"b", 12, 4, 0},
                                     {"pairs", 16, 24, 8},  // vec2[3]: std430 keeps stride 8
                                     {"c", 40, 4, 0},
                                     {"inner", 48, 24, 0},  // 44 rounded up to 16
                                     {"inner.direction", 48, 12, 0},
                                     {"inner.weight", 60, 4, 0},
                                     {"inner.uv", 64, 8, 0},
                                     {"m", 80, 48, 0},  // 48 + 32; vec3 columns still 16 apart
                                     {"d", 128, 4, 0},
                                     {"items", 144, 0, 32},  // Inner[]: 132 rounded up to 16, stride 32
                                     {"items[].direction", 144, 12, 0},
                                     {"items[].weight", 156, 4, 0},
                                     {"items[].uv", 160, 8, 0},
                                 });
    EXPECT_EQ(ssbo->blockSize, 144u) << "the bytes before the runtime-sized array";
}

TEST(BlockLayoutReflection, PushConstantOffsetsMatchTheHandDerivation) {
    const ShaderReflection& r = layoutsReflection();
    EXPECT_EQ(r.pushConstantBlock, "Push");
    expectMembers(r.pushConstantMembers, {
                                             {"a", 0, 12, 0},
                                             {"b", 12, 4, 0},
                                             {"pairs", 16, 16, 8},
                                             {"inner", 32, 24, 0},
                                             {"inner.direction", 32, 12, 0},
                                             {"inner.weight", 44, 4, 0},
                                             {"inner.uv", 48, 8, 0},
                                             {"last", 64, 4, 0},  // 32 + 32
                                         });
    EXPECT_EQ(r.pushConstantSize, 68u);
}

// Host twins of Push: C++ lays glm::vec3 at 4-byte alignment, so the shader's padding is
// explicit (a tail the GLSL struct does not name).
struct HostInner {
    glm::vec3 direction;
    float weight;
    glm::vec2 uv;
    float tail[2];
};
HostLayout hostInnerLayout() { return LW_HOST_LAYOUT(HostInner, direction, weight, uv); }

struct HostPush {
    glm::vec3 a;
    float b;
    glm::vec2 pairs[2];
    HostInner inner;
    int32_t last;
};
HostLayout hostPushLayout() {
    return LW_HOST_LAYOUT(HostPush, a, b, pairs, last).nest("inner", offsetof(HostPush, inner), hostInnerLayout());
}

std::string checkError(const HostLayout& host) {
    const ShaderReflection& r = layoutsReflection();
    try {
        checkHostLayout("block_layouts.comp: push-constant block 'Push'", r.pushConstantSize, r.pushConstantMembers, host);
    } catch (const Error& error) {
        return error.what();
    }
    return "";
}

void expectMentions(const std::string& message, const std::vector<std::string>& parts) {
    EXPECT_FALSE(message.empty()) << "no error";
    for (const std::string& part : parts) EXPECT_NE(message.find(part), std::string::npos) << part << " in: " << message;
}

TEST(HostLayoutCheck, MatchingHostLayoutPasses) { EXPECT_EQ(checkError(hostPushLayout()), ""); }

TEST(HostLayoutCheck, SwappedMembersNameTheMemberAndBothOffsets) {
    struct Swapped {
        float b;
        glm::vec3 a;
        glm::vec2 pairs[2];
        HostInner inner;
        int32_t last;
    };
    const HostLayout host = LW_HOST_LAYOUT(Swapped, a, b, pairs, last).nest("inner", offsetof(Swapped, inner), hostInnerLayout());
    expectMentions(checkError(host),
                   {"block_layouts.comp", "'Push'", "member 'a'", "offset 0, 12 bytes", "offset 4, 12 bytes", "Swapped"});
}

TEST(HostLayoutCheck, UndescribedShaderMemberIsAnError) {
    const HostLayout host = LW_HOST_LAYOUT(HostPush, a, b, pairs).nest("inner", offsetof(HostPush, inner), hostInnerLayout());
    expectMentions(checkError(host), {"member 'last'", "offset 64, 4 bytes", "not described", "HostPush"});
}

TEST(HostLayoutCheck, UndescribedNestedMemberIsAnError) {
    const HostLayout inner = LW_HOST_LAYOUT(HostInner, direction, uv);
    const HostLayout host = LW_HOST_LAYOUT(HostPush, a, b, pairs, last).nest("inner", offsetof(HostPush, inner), inner);
    expectMentions(checkError(host), {"member 'inner.weight'", "offset 44, 4 bytes", "not described"});
}

TEST(HostLayoutCheck, WholeNestedStructDescribesItsMembers) {
    const HostLayout host = LW_HOST_LAYOUT(HostPush, a, b, pairs, inner, last);
    EXPECT_EQ(checkError(host), "");
}

TEST(HostLayoutCheck, HostMemberMissingFromTheShaderIsAnError) {
    struct Extra {
        glm::vec3 a;
        float b;
        glm::vec2 pairs[2];
        HostInner inner;
        int32_t last;
        int32_t extra;
    };
    const HostLayout host = LW_HOST_LAYOUT(Extra, a, b, pairs, inner, last, extra);
    expectMentions(checkError(host), {"member 'extra'", "offset 68, 4 bytes", "not in the shader's block"});
}

TEST(HostLayoutCheck, WrongMemberSizeNamesTheMember) {
    struct Narrow {
        glm::vec3 a;
        float b;
        glm::vec2 pairs[2];
        HostInner inner;
        int16_t last;
    };
    const HostLayout host = LW_HOST_LAYOUT(Narrow, a, b, pairs, inner, last);
    expectMentions(checkError(host), {"member 'last'", "offset 64, 4 bytes", "offset 64, 2 bytes"});
}

TEST(HostLayoutCheck, ArrayOfTheWrongStrideNamesTheMember) {
    struct Flat {  // float[4] where the shader has vec2[2]: same bytes, stride 4 not 8
        glm::vec3 a;
        float b;
        float pairs[4];
        HostInner inner;
        int32_t last;
    };
    const HostLayout host = LW_HOST_LAYOUT(Flat, a, b, pairs, inner, last);
    expectMentions(checkError(host), {"member 'pairs'", "array stride of 8 bytes in the shader but 4"});
}

TEST(HostLayoutCheck, HostStructSmallerThanTheBlockIsAnError) {
    HostLayout host = hostPushLayout();
    host.size = 64;
    expectMentions(checkError(host), {"64 bytes, the shader's block 68"});
}

TEST(HostLayoutCheck, NaiveStd140HostStructNamesTheArray) {
    // The classic mistake: vec2[3] in a std140 block taken for 24 packed bytes.
    struct Naive {
        glm::vec3 a;
        float b;
        glm::vec2 pairs[3];
    };
    const ShaderBinding* ubo = layoutsReflection().find("Std140Block");
    ASSERT_NE(ubo, nullptr);
    try {
        checkHostLayout("Std140Block", ubo->blockSize, ubo->members, LW_HOST_LAYOUT(Naive, a, b, pairs));
        ADD_FAILURE() << "no error";
    } catch (const Error& error) {
        expectMentions(error.what(), {"member 'pairs'", "offset 16, 48 bytes", "offset 16, 24 bytes"});
    }
}

TEST(HostLayoutCheck, RuntimeArrayOfRecordsAfterAHeader) {
    const ShaderBinding* ssbo = layoutsReflection().find("Std430Block");
    ASSERT_NE(ssbo, nullptr);
    struct Header {  // std430 twin of Std430Block's fixed part
        glm::vec3 a;
        float b;
        glm::vec2 pairs[3];
        float c;
        float gap;
        HostInner inner;
        glm::vec4 m[3];  // mat3 columns, 16 apart
        float d;
        float tail[3];
    };
    HostLayout host = LW_HOST_LAYOUT(Header, a, b, pairs, c, inner, m, d);
    host.runtimeArray("items", sizeof(Header), hostInnerLayout());
    EXPECT_NO_THROW(checkHostLayout("Std430Block", ssbo->blockSize, ssbo->members, host));

    HostLayout packed = host;  // records of 24 bytes: the stride is wrong
    packed.members.erase(packed.members.end() - 4, packed.members.end());
    packed.runtimeArray("items", sizeof(Header), HostLayout{"PackedInner", 24, hostInnerLayout().members});
    try {
        checkHostLayout("Std430Block", ssbo->blockSize, ssbo->members, packed);
        ADD_FAILURE() << "no error";
    } catch (const Error& error) {
        expectMentions(error.what(), {"member 'items'", "array stride of 32 bytes in the shader but 24"});
    }
}

using HostLayoutPipeline = test::GpuTest;

TEST_F(HostLayoutPipeline, CreationChecksPushConstantsAndBlocksNamingTheShader) {
    EXPECT_NO_THROW(ComputePipeline(context(), compiler(), "block_layouts.comp", HostBlockLayouts{hostPushLayout()}));
    try {
        ComputePipeline(context(), compiler(), "block_layouts.comp",
                        HostBlockLayouts{LW_HOST_LAYOUT(HostPush, a, b, pairs, inner)});
        ADD_FAILURE() << "no error";
    } catch (const Error& error) {
        expectMentions(error.what(), {"block_layouts.comp: push-constant block 'Push'", "member 'last'"});
    }
    try {
        ComputePipeline(context(), compiler(), "block_layouts.comp",
                        HostBlockLayouts{hostPushLayout(), {{"Std431Block", hostInnerLayout()}}});
        ADD_FAILURE() << "no error";
    } catch (const Error& error) {
        expectMentions(error.what(), {"block_layouts.comp: no block named 'Std431Block'"});
    }
}

}  // namespace
}  // namespace lw
