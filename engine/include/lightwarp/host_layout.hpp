#pragma once
// Host-side descriptions of the C++ structs a pass writes into push constants and buffers,
// checked member by member against the shader's reflected block when a pipeline is created
// (docs/architecture.md, "Host and shader struct layouts"). Declared once, next to the struct:
//
//     struct TensorConstants { float depthThreshold; uint32_t outputCurvature; };
//     inline const HostLayout& tensorConstantsLayout() {
//         static const HostLayout layout = LW_HOST_LAYOUT(TensorConstants, depthThreshold, outputCurvature);
//         return layout;
//     }
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "lightwarp/shader.hpp"

namespace lw {

// One member as the host lays it out; `name` is the GLSL member's (dotted for nested members).
struct HostMember {
    std::string name;
    uint32_t offset = 0;
    uint32_t size = 0;         // bytes; 0 for a runtime-sized array
    uint32_t arrayStride = 0;  // element size of a C array member, else 0
};

template <class Member>
HostMember hostMember(const char* name, size_t offset) {
    uint32_t arrayStride = 0;
    if constexpr (std::is_array_v<Member>) arrayStride = static_cast<uint32_t>(sizeof(std::remove_extent_t<Member>));
    return {name, static_cast<uint32_t>(offset), static_cast<uint32_t>(sizeof(Member)), arrayStride};
}

struct HostLayout {
    std::string type;   // the C++ type, named in errors
    uint32_t size = 0;  // sizeof the type
    std::vector<HostMember> members;

    // Adds the member `name` at `offset`, a struct laid out as `inner`, and its members as
    // "name.member" (the shader's flattened names).
    HostLayout& nest(const std::string& name, uint32_t offset, const HostLayout& inner);
    // Adds the runtime-sized array `name` of `element` records starting at `offset` (after
    // the struct, like lights[] after a header), and the element's members as "name[].member".
    HostLayout& runtimeArray(const std::string& name, uint32_t offset, const HostLayout& element);
};

inline HostLayout hostLayout(const char* type, size_t size, std::vector<HostMember> members) {
    return {type, static_cast<uint32_t>(size), std::move(members)};
}

// The layouts a pass hands to pipeline creation: its push constants and the buffer blocks it
// fills (or reads back), by block name or instance name. Blocks not named here are not checked.
struct HostBlockLayouts {
    std::optional<HostLayout> pushConstants;
    std::map<std::string, HostLayout> buffers;
};

// Checks `host` against a reflected block: every host member exists in the block with the
// same offset, size and (for arrays) stride; every block member is described by the host, itself
// or through an enclosing member; the host struct covers the block. Throws lw::Error naming
// `block` ("file: push-constant block 'Params'"), the member and both offsets and sizes.
void checkHostLayout(const std::string& block, uint32_t blockSize, const std::vector<BlockMember>& members,
                     const HostLayout& host);

}  // namespace lw

// A HostMember for `Type::member`: its name, offsetof and sizeof.
#define LW_HOST_MEMBER(Type, member) ::lw::hostMember<decltype(Type::member)>(#member, offsetof(Type, member))

// The HostLayout of `Type` from up to 16 of its members; the C++ member names must be the GLSL ones.
#define LW_HOST_LAYOUT(Type, ...) ::lw::hostLayout(#Type, sizeof(Type), {LW_HOST_MEMBERS_(Type, __VA_ARGS__)})

#define LW_HOST_MEMBERS_(T, ...)                                                                                              \
    LW_HOST_PICK_(__VA_ARGS__, LW_HOST_16_, LW_HOST_15_, LW_HOST_14_, LW_HOST_13_, LW_HOST_12_, LW_HOST_11_, LW_HOST_10_,     \
                  LW_HOST_9_, LW_HOST_8_, LW_HOST_7_, LW_HOST_6_, LW_HOST_5_, LW_HOST_4_, LW_HOST_3_, LW_HOST_2_, LW_HOST_1_) \
    (T, __VA_ARGS__)
#define LW_HOST_PICK_(_1, _2, _3, _4, _5, _6, _7, _8, _9, _10, _11, _12, _13, _14, _15, _16, name, ...) name
#define LW_HOST_1_(T, a) LW_HOST_MEMBER(T, a)
#define LW_HOST_2_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_1_(T, __VA_ARGS__)
#define LW_HOST_3_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_2_(T, __VA_ARGS__)
#define LW_HOST_4_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_3_(T, __VA_ARGS__)
#define LW_HOST_5_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_4_(T, __VA_ARGS__)
#define LW_HOST_6_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_5_(T, __VA_ARGS__)
#define LW_HOST_7_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_6_(T, __VA_ARGS__)
#define LW_HOST_8_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_7_(T, __VA_ARGS__)
#define LW_HOST_9_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_8_(T, __VA_ARGS__)
#define LW_HOST_10_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_9_(T, __VA_ARGS__)
#define LW_HOST_11_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_10_(T, __VA_ARGS__)
#define LW_HOST_12_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_11_(T, __VA_ARGS__)
#define LW_HOST_13_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_12_(T, __VA_ARGS__)
#define LW_HOST_14_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_13_(T, __VA_ARGS__)
#define LW_HOST_15_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_14_(T, __VA_ARGS__)
#define LW_HOST_16_(T, a, ...) LW_HOST_MEMBER(T, a), LW_HOST_15_(T, __VA_ARGS__)
