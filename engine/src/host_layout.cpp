#include "lightwarp/host_layout.hpp"

#include <algorithm>

#include "lightwarp/error.hpp"

namespace lw {

namespace {

std::string placement(uint32_t offset, uint32_t size) {
    return "offset " + std::to_string(offset) + ", " + (size ? std::to_string(size) + " bytes" : "runtime-sized");
}

// "view.extent" lies inside "view"; "lights[].vector" inside "lights".
bool encloses(const std::string& outer, const std::string& inner) {
    return inner.size() > outer.size() && inner.compare(0, outer.size(), outer) == 0 &&
           (inner[outer.size()] == '.' || inner.compare(outer.size(), 3, "[].") == 0);
}

void append(HostLayout& layout, const std::string& prefix, uint32_t offset, const HostLayout& inner) {
    for (const HostMember& member : inner.members)
        layout.members.push_back({prefix + member.name, offset + member.offset, member.size, member.arrayStride});
}

}  // namespace

HostLayout& HostLayout::nest(const std::string& name, uint32_t offset, const HostLayout& inner) {
    members.push_back({name, offset, inner.size, 0});
    append(*this, name + ".", offset, inner);
    return *this;
}

HostLayout& HostLayout::runtimeArray(const std::string& name, uint32_t offset, const HostLayout& element) {
    members.push_back({name, offset, 0, element.size});
    append(*this, name + "[].", offset, element);
    return *this;
}

void checkHostLayout(const std::string& block, uint32_t blockSize, const std::vector<BlockMember>& members,
                     const HostLayout& host) {
    const std::string hostName = "the host's " + host.type;
    for (const HostMember& hostMember : host.members) {
        auto shader = std::find_if(members.begin(), members.end(),
                                   [&](const BlockMember& member) { return member.name == hostMember.name; });
        if (shader == members.end())
            throw Error(block + ": member '" + hostMember.name + "' of " + hostName + " (" +
                        placement(hostMember.offset, hostMember.size) + ") is not in the shader's block");
        // A struct's trailing padding is not in the SPIR-V: the host's may be larger.
        const bool sizeMatches = shader->isStruct ? hostMember.size >= shader->size : hostMember.size == shader->size;
        if (shader->offset != hostMember.offset || !sizeMatches)
            throw Error(block + ": member '" + hostMember.name + "' is at " + placement(shader->offset, shader->size) +
                        " in the shader but at " + placement(hostMember.offset, hostMember.size) + " in " + hostName);
        // A host C array may stand for a GLSL vector (float[2] for vec2); a GLSL array needs the same stride.
        if (shader->arrayStride && shader->arrayStride != hostMember.arrayStride)
            throw Error(block + ": member '" + hostMember.name + "' has an array stride of " +
                        std::to_string(shader->arrayStride) + " bytes in the shader but " +
                        std::to_string(hostMember.arrayStride) + " in " + hostName);
    }
    // A member the host does not describe would be pushed or uploaded uninitialized. A host
    // member describes the shader's members inside it only when the host lists none of them
    // (a struct taken whole); a nested layout must be complete.
    auto listsInner = [&](const HostMember& outer) {
        return std::any_of(host.members.begin(), host.members.end(),
                           [&](const HostMember& inner) { return encloses(outer.name, inner.name); });
    };
    for (const BlockMember& member : members) {
        const bool described = std::any_of(host.members.begin(), host.members.end(), [&](const HostMember& hostMember) {
            return hostMember.name == member.name || (encloses(hostMember.name, member.name) && !listsInner(hostMember));
        });
        if (!described)
            throw Error(block + ": member '" + member.name + "' (" + placement(member.offset, member.size) +
                        ") is not described by " + hostName + ", which would leave it uninitialized");
    }
    if (host.size < blockSize)
        throw Error(block + ": " + hostName + " is " + std::to_string(host.size) + " bytes, the shader's block " +
                    std::to_string(blockSize));
}

}  // namespace lw
