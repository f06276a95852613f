#pragma once
// The host's own lightwarp node: it declares no pass, only imports the G-buffer the host
// rendered, so lightwarp's nodes connect to it like to the built-in GBuffer node.
#include <array>

#include "lightwarp/node.hpp"
#include "lightwarp/resources.hpp"

namespace host {

class ImportedGBufferNode : public lw::Node {
public:
    static const lw::NodeTypeInfo& typeInfo();
    void setup(lw::NodeSetup& setup) override;
    // The images the next setup() imports: normal, depth, albedo (owned by the host).
    void setImages(const lw::Image& normal, const lw::Image& depth, const lw::Image& albedo) {
        images_ = {&normal, &depth, &albedo};
    }

private:
    std::array<const lw::Image*, 3> images_{};
};

}  // namespace host
